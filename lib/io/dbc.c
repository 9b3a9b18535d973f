/* DBC reader (lib/io/dbc.h). A small tokenizer (identifiers, numbers,
 * strings that may span lines, one-character punctuation) feeds a
 * keyword-driven parser. Statements the daemon does not need are skipped up
 * to their ';' so that any comment, attribute or value table a tool writes
 * passes; what is kept is validated: every signal lies inside its message,
 * signals that can be present together do not overlap, names and ids are
 * unique. Messages and signals go into a scratch copy, so *ret is untouched
 * on failure. */
#include "io/dbc.h"
#include "io/dbc_internal.h"
#include "io/slurp.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/candump.h"

#define MAX_FILE_BYTES (16u << 20)
#define INDEPENDENT_ID 0xC0000000u
#define INDEPENDENT_NAME "VECTOR__INDEPENDENT_SIG_MSG"
#define TRY(expr)                                                                                  \
    do {                                                                                           \
        int rc_ = (expr);                                                                          \
        if (rc_ < 0)                                                                               \
            return rc_;                                                                            \
    } while (0)

typedef enum ttype { T_EOF, T_IDENT, T_NUM, T_STR, T_PUNCT } ttype;

typedef struct tok {
    ttype type;
    const char *s; /* T_STR: the content between the quotes */
    size_t n;
    unsigned line;
    int col0; /* first character of its line */
} tok;

typedef struct parser {
    const char *p, *end, *line_start;
    unsigned line;
    tok t;
    const char *name;
    char *err;
    size_t errlen;
    bc_dbc *db;
} parser;

/* Every top-level keyword (they end NS_ and BU_ lists and SG_ receivers),
 * and those whose statement ends with ';' and is not needed. */
#define KEYWORDS " VERSION NS_ BS_ BU_ BO_ SG_ SIG_VALTYPE_ SG_MUL_VAL_ NS_DESC_" SKIPPED
#define SKIPPED                                                                                    \
    " CM_ BA_DEF_ BA_DEF_DEF_ BA_ VAL_ VAL_TABLE_ BO_TX_BU_ EV_ ENVVAR_DATA_ SGTYPE_"              \
    " SGTYPE_VAL_ BA_DEF_SGTYPE_ BA_SGTYPE_ SIG_TYPE_REF_ SIG_GROUP_ SIGTYPE_VALTYPE_"             \
    " BA_DEF_REL_ BA_REL_ BA_DEF_DEF_REL_ BU_SG_REL_ BU_EV_REL_ BU_BO_REL_ CAT_DEF_ CAT_"          \
    " FILTER EV_DATA_ "

static int fail(parser *p, int code, unsigned line, const char *fmt, ...)
{
    char msg[192];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    for (char *c = msg; *c; c++) /* names and strings quoted from the file: one line */
        if ((unsigned char)*c < ' ')
            *c = ' ';
    if (p->errlen > 0)
        snprintf(p->err, p->errlen, "%s:%u: %s", p->name, line, msg);
    return code;
}

static int tok_is(const tok *t, const char *word)
{
    size_t n = strlen(word);
    return t->type == T_IDENT && t->n == n && memcmp(t->s, word, n) == 0;
}

static int tok_punct(const tok *t, char c)
{
    return t->type == T_PUNCT && t->s[0] == c;
}

/* 1 if the token is one of the space-separated words (" A B C "). */
static int in_words(const tok *t, const char *words)
{
    if (t->type != T_IDENT || t->n > 32)
        return 0;
    for (const char *w = strstr(words, " "); w; w = strstr(w + 1, " "))
        if (strncmp(w + 1, t->s, t->n) == 0 && w[1 + t->n] == ' ')
            return 1;
    return 0;
}

/* What the current token is, for messages: 'BO_', "a string", end of file. */
static const char *found(const parser *p, char *buf, size_t n)
{
    const tok *t = &p->t;
    int len = t->n > 24 ? 24 : (int)t->n;
    if (t->type == T_EOF)
        return "end of file";
    snprintf(buf, n, t->type == T_STR ? "\"%.*s%s\"" : "'%.*s%s'", len, t->s,
             t->n > 24 ? "..." : "");
    return buf;
}

static int expected(parser *p, const char *what)
{
    char b[40];
    return fail(p, -EINVAL, p->t.line, "expected %s, found %s", what, found(p, b, sizeof b));
}

static int is_ident_start(char c)
{
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_';
}

static int is_digit(char c)
{
    return c >= '0' && c <= '9';
}

/* Lex the next token into p->t. */
static int advance(parser *p)
{
    const char *s = p->p, *e = p->end;
    for (;;) {
        while (s < e && (*s == ' ' || *s == '\t' || *s == '\r' || *s == '\v' || *s == '\f'))
            s++;
        if (s < e && *s == '\n') {
            p->line++;
            p->line_start = ++s;
            continue;
        }
        if (e - s >= 2 && s[0] == '/' && s[1] == '/') { /* not DBC, but harmless */
            while (s < e && *s != '\n')
                s++;
            continue;
        }
        break;
    }
    tok *t = &p->t;
    t->s = s;
    t->line = p->line;
    t->col0 = s == p->line_start;
    if (s == e) {
        t->type = T_EOF;
        t->n = 0;
    } else if (is_ident_start(*s)) {
        const char *b = s;
        while (s < e && (is_ident_start(*s) || is_digit(*s)))
            s++;
        t->type = T_IDENT;
        t->n = (size_t)(s - b);
    } else if (is_digit(*s) || ((*s == '-' || *s == '+' || *s == '.') && e - s >= 2 &&
                                (is_digit(s[1]) || (s[1] == '.' && *s != '.')))) {
        const char *b = s++;
        while (s < e && (is_digit(*s) || *s == '.' ||
                         ((*s == 'e' || *s == 'E') && e - s >= 2 &&
                          (is_digit(s[1]) || s[1] == '+' || s[1] == '-')))) {
            if (*s == 'e' || *s == 'E')
                s++; /* and its sign or first digit */
            s++;
        }
        t->type = T_NUM;
        t->n = (size_t)(s - b);
    } else if (*s == '"') {
        unsigned line = p->line;
        const char *b = ++s;
        while (s < e && *s != '"') {
            if (*s == '\\' && e - s >= 2)
                s++;
            if (*s == '\n') {
                p->line++;
                p->line_start = s + 1;
            }
            s++;
        }
        if (s == e)
            return fail(p, -EINVAL, line, "string starting here has no closing '\"'");
        t->type = T_STR;
        t->s = b;
        t->n = (size_t)(s - b);
        s++;
    } else if (*s && strchr(":;|@()[],+-", *s)) {
        t->type = T_PUNCT;
        t->n = 1;
        s++;
    } else {
        return fail(p, -EINVAL, p->line, "unexpected character 0x%02X", (unsigned char)*s);
    }
    p->p = s;
    return 0;
}

static int expect_punct(parser *p, char c, const char *what)
{
    if (!tok_punct(&p->t, c))
        return expected(p, what);
    return advance(p);
}

/* Copy an identifier or string token into dst[n]. */
static int take_text(parser *p, char *dst, size_t n, const char *what)
{
    if (p->t.n >= n)
        return fail(p, -EINVAL, p->t.line, "%s '%.24s...' longer than %zu characters", what, p->t.s,
                    n - 1);
    memcpy(dst, p->t.s, p->t.n);
    dst[p->t.n] = '\0';
    return advance(p);
}

static int take_ident(parser *p, char *dst, size_t n, const char *what)
{
    if (p->t.type != T_IDENT || in_words(&p->t, KEYWORDS))
        return expected(p, what);
    return take_text(p, dst, n, what);
}

static int take_uint(parser *p, unsigned long max, unsigned long *ret, const char *what)
{
    unsigned long v = 0;
    if (p->t.type != T_NUM)
        return expected(p, what);
    for (size_t i = 0; i < p->t.n; i++) {
        if (!is_digit(p->t.s[i]))
            return expected(p, what);
        v = v * 10 + (unsigned long)(p->t.s[i] - '0');
        if (v > max)
            return fail(p, -EINVAL, p->t.line, "%s %.*s is above %lu", what, (int)p->t.n, p->t.s,
                        max);
    }
    *ret = v;
    return advance(p);
}

static int take_double(parser *p, double *ret, const char *what)
{
    char buf[64], *endp;
    if (p->t.type != T_NUM || p->t.n >= sizeof buf)
        return expected(p, what);
    memcpy(buf, p->t.s, p->t.n);
    buf[p->t.n] = '\0';
    double v = strtod(buf, &endp);
    if (*endp != '\0' || !isfinite(v))
        return fail(p, -EINVAL, p->t.line, "%s '%s' is not a finite decimal number", what, buf);
    *ret = v;
    return advance(p);
}

static int skip_statement(parser *p)
{
    unsigned line = p->t.line;
    char kw[24];
    snprintf(kw, sizeof kw, "%.*s", (int)p->t.n, p->t.s);
    TRY(advance(p));
    while (!tok_punct(&p->t, ';')) {
        if (p->t.type == T_EOF)
            return fail(p, -EINVAL, line, "%s statement has no terminating ';'", kw);
        TRY(advance(p));
    }
    return advance(p);
}

/* "m<k>" or "m<k>M" */
static int parse_mux_indicator(parser *p, bc_dbc_signal *s, int *extended)
{
    const tok *t = &p->t;
    if (tok_is(t, "M")) {
        s->mux = BC_DBC_MULTIPLEXOR;
        return advance(p);
    }
    size_t i = 1;
    unsigned long k = 0;
    if (t->type == T_IDENT && t->s[0] == 'm' && t->n >= 2) {
        for (; i < t->n && is_digit(t->s[i]) && k <= UINT32_MAX; i++)
            k = k * 10 + (unsigned long)(t->s[i] - '0');
        if (i > 1 && k <= UINT32_MAX && (i == t->n || (i + 1 == t->n && t->s[i] == 'M'))) {
            s->mux = BC_DBC_MULTIPLEXED;
            s->mux_value = (uint32_t)k;
            *extended = i != t->n;
            return advance(p);
        }
    }
    return expected(p, "':' or a multiplexer indicator (M, m<k>) after the signal name");
}

static int parse_signal(parser *p, bc_dbc_signal *s, int *extended)
{
    unsigned long start, len, order;
    memset(s, 0, sizeof *s);
    *extended = 0;
    TRY(advance(p)); /* SG_ */
    TRY(take_ident(p, s->name, sizeof s->name, "the signal name"));
    if (!tok_punct(&p->t, ':'))
        TRY(parse_mux_indicator(p, s, extended));
    TRY(expect_punct(p, ':', "':' after the signal name"));
    TRY(take_uint(p, 511, &start, "the start bit"));
    TRY(expect_punct(p, '|', "'|' between start bit and length"));
    unsigned line = p->t.line;
    TRY(take_uint(p, 64, &len, "the signal length in bits"));
    if (len == 0)
        return fail(p, -EINVAL, line, "signal %s has length 0 (expected 1..64 bits)", s->name);
    TRY(expect_punct(p, '@', "'@' and the byte order (0 Motorola, 1 Intel)"));
    TRY(take_uint(p, 1, &order, "the byte order 0 (Motorola) or 1 (Intel)"));
    if (!tok_punct(&p->t, '+') && !tok_punct(&p->t, '-'))
        return expected(p, "'+' (unsigned) or '-' (signed) after the byte order");
    s->is_signed = p->t.s[0] == '-';
    TRY(advance(p));
    s->start_bit = (uint16_t)start;
    s->length_bits = (uint8_t)len;
    s->little_endian = (uint8_t)order;
    TRY(expect_punct(p, '(', "'(' and factor,offset"));
    line = p->t.line;
    TRY(take_double(p, &s->factor, "the factor"));
    if (s->factor == 0)
        return fail(p, -EINVAL, line, "signal %s has factor 0 (expected a non-zero factor)",
                    s->name);
    TRY(expect_punct(p, ',', "',' between factor and offset"));
    TRY(take_double(p, &s->offset, "the offset"));
    TRY(expect_punct(p, ')', "')' after the offset"));
    TRY(expect_punct(p, '[', "'[' and min|max"));
    TRY(take_double(p, &s->min, "the minimum"));
    TRY(expect_punct(p, '|', "'|' between minimum and maximum"));
    TRY(take_double(p, &s->max, "the maximum"));
    TRY(expect_punct(p, ']', "']' after the maximum"));
    if (p->t.type != T_STR)
        return expected(p, "the unit as a string \"...\"");
    TRY(take_text(p, s->unit, sizeof s->unit, "unit"));
    while ((p->t.type == T_IDENT && !in_words(&p->t, KEYWORDS)) || tok_punct(&p->t, ','))
        TRY(advance(p)); /* receivers */
    return 0;
}

/* Which signals cannot be present together: plain and multiplexor signals
 * with anything, multiplexed ones with the same mux value. */
static int check_overlaps(parser *p, const bc_dbc_message *m)
{
    uint64_t a[8], b[8];
    for (size_t i = 0; i < m->n_signals; i++) {
        const bc_dbc_signal *si = &p->db->signals[m->first_signal + i];
        bc__dbc_signal_mask(si, a);
        for (size_t j = 0; j < i; j++) {
            const bc_dbc_signal *sj = &p->db->signals[m->first_signal + j];
            if (si->mux == BC_DBC_MULTIPLEXED && sj->mux == BC_DBC_MULTIPLEXED &&
                si->mux_value != sj->mux_value)
                continue;
            bc__dbc_signal_mask(sj, b);
            for (size_t w = 0; w < 8; w++)
                if (a[w] & b[w])
                    return fail(p, -EINVAL, m->line, "signals %s and %s of message %s overlap",
                                sj->name, si->name, m->name);
        }
    }
    return 0;
}

static int add_signal(parser *p, bc_dbc_message *m, const bc_dbc_signal *s, unsigned line)
{
    bc_dbc *db = p->db;
    const char *order = s->little_endian ? "Intel" : "Motorola";
    int end = bc__dbc_signal_end(s);
    if (end < 0 || end > m->length)
        return fail(p, -EINVAL, line,
                    "signal %s (start bit %u, %u bits, %s) reaches past the %u bytes of message %s",
                    s->name, s->start_bit, s->length_bits, order, m->length, m->name);
    for (size_t i = 0; i < m->n_signals; i++)
        if (strcmp(db->signals[m->first_signal + i].name, s->name) == 0)
            return fail(p, -EINVAL, line, "signal %s defined twice in message %s", s->name,
                        m->name);
    if (m->n_signals == BC_DBC_MAX_SIGNALS)
        return fail(p, -ENOSPC, line, "message %s has more than %d signals (BC_DBC_MAX_SIGNALS)",
                    m->name, BC_DBC_MAX_SIGNALS);
    if (db->n_signals == BC_DBC_MAX_SIGNALS_TOTAL)
        return fail(p, -ENOSPC, line, "more than %d signals in the file (BC_DBC_MAX_SIGNALS_TOTAL)",
                    BC_DBC_MAX_SIGNALS_TOTAL);
    if (s->mux == BC_DBC_MULTIPLEXOR) {
        if (m->mux_signal >= 0)
            m->unsupported = "more than one multiplexor (M) in a message is not supported";
        else
            m->mux_signal = (int8_t)m->n_signals;
    }
    db->signals[db->n_signals++] = *s;
    m->n_signals++;
    return 0;
}

/* BO_ <id> <name>: <length> <sender>, then its SG_ lines. */
static int parse_message(parser *p)
{
    bc_dbc *db = p->db;
    bc_dbc_message m;
    bc_dbc_signal s;
    unsigned long id, len;
    memset(&m, 0, sizeof m);
    m.line = p->t.line;
    m.mux_signal = -1;
    m.first_signal = (uint16_t)db->n_signals;
    TRY(advance(p));
    TRY(take_uint(p, UINT32_MAX, &id, "the message id (decimal)"));
    TRY(take_ident(p, m.name, sizeof m.name, "the message name"));
    TRY(expect_punct(p, ':', "':' after the message name"));
    unsigned line = p->t.line;
    TRY(take_uint(p, 64, &len, "the message length in bytes (0..64)"));
    TRY(take_ident(p, m.sender, sizeof m.sender, "the sending node (or Vector__XXX)"));
    m.length = (uint8_t)len;
    int dropped = id == INDEPENDENT_ID && strcmp(m.name, INDEPENDENT_NAME) == 0;
    if (!dropped && (id & 0x80000000u)) {
        if ((id & 0x7FFFFFFFu) > BC_CAN_EFF_MASK)
            return fail(p, -EINVAL, m.line, "message %s: id %lu has bit 29 or 30 set", m.name, id);
        m.can_id = (uint32_t)id;
    } else if (!dropped) {
        if (id > BC_CAN_SFF_MASK)
            return fail(p, -EINVAL, m.line,
                        "message %s: 11-bit id %lu is above 2047 (add 2147483648, bit 31, "
                        "for a 29-bit id)",
                        m.name, id);
        m.can_id = (uint32_t)id;
    }
    if (len > 8 && !bc_canfd_len_valid(len))
        return fail(p, -EINVAL, line,
                    "message %s: length %lu is not a CAN FD length (0..8, 12, 16, 20, 24, 32, 48, "
                    "64)",
                    m.name, len);
    for (size_t i = 0; !dropped && i < db->n_messages; i++) {
        if (db->messages[i].can_id == m.can_id)
            return fail(p, -EINVAL, m.line, "message id %lu defined twice (first on line %u)", id,
                        db->messages[i].line);
        if (strcmp(db->messages[i].name, m.name) == 0)
            return fail(p, -EINVAL, m.line, "message %s defined twice (first on line %u)", m.name,
                        db->messages[i].line);
    }
    if (!dropped && db->n_messages == BC_DBC_MAX_MESSAGES)
        return fail(p, -ENOSPC, m.line, "more than %d messages (BC_DBC_MAX_MESSAGES)",
                    BC_DBC_MAX_MESSAGES);
    while (tok_is(&p->t, "SG_")) {
        int ext;
        line = p->t.line;
        TRY(parse_signal(p, &s, &ext));
        if (ext)
            m.unsupported = "extended multiplexing (m<k>M) is not supported";
        if (!dropped)
            TRY(add_signal(p, &m, &s, line));
    }
    if (dropped)
        return 0;
    for (size_t i = 0; i < m.n_signals && m.mux_signal < 0; i++)
        if (db->signals[m.first_signal + i].mux == BC_DBC_MULTIPLEXED)
            return fail(p, -EINVAL, m.line,
                        "message %s has multiplexed signals (m<k>) but no multiplexor (M)", m.name);
    if (!m.unsupported)
        TRY(check_overlaps(p, &m));
    db->messages[db->n_messages++] = m;
    return 0;
}

/* The message of a DBC id in a statement after the BO_, or NULL. */
static bc_dbc_message *message_of(parser *p, unsigned long id)
{
    for (size_t i = 0; i < p->db->n_messages; i++)
        if (p->db->messages[i].can_id == id)
            return &p->db->messages[i];
    return NULL;
}

/* SIG_VALTYPE_ <id> <signal> : <0|1|2> ; */
static int parse_valtype(parser *p)
{
    unsigned long id, type;
    char name[BC_DBC_NAME_MAX];
    unsigned line = p->t.line;
    TRY(advance(p));
    TRY(take_uint(p, UINT32_MAX, &id, "the message id"));
    TRY(take_ident(p, name, sizeof name, "the signal name"));
    if (tok_punct(&p->t, ':'))
        TRY(advance(p));
    TRY(take_uint(p, 2, &type, "the value type 0 (integer), 1 (float32) or 2 (float64)"));
    TRY(expect_punct(p, ';', "';' after SIG_VALTYPE_"));
    bc_dbc_message *m = message_of(p, id);
    if (!m && id == INDEPENDENT_ID)
        return 0;
    if (!m)
        return fail(p, -EINVAL, line, "SIG_VALTYPE_ for message id %lu, which no BO_ defines", id);
    for (size_t i = 0; i < m->n_signals; i++) {
        bc_dbc_signal *s = &p->db->signals[m->first_signal + i];
        if (strcmp(s->name, name) != 0)
            continue;
        if (type != 0 && s->length_bits != (type == 1 ? 32 : 64))
            return fail(p, -EINVAL, line, "signal %s is %u bits; SIG_VALTYPE_ %lu needs %d", name,
                        s->length_bits, type, type == 1 ? 32 : 64);
        s->value_type = (uint8_t)type;
        return 0;
    }
    return fail(p, -EINVAL, line, "SIG_VALTYPE_ for signal %s, which message %s does not have",
                name, m->name);
}

/* SG_MUL_VAL_ <id> ... ; marks the message as using extended multiplexing. */
static int parse_mul_val(parser *p)
{
    unsigned long id;
    unsigned line = p->t.line;
    TRY(advance(p));
    TRY(take_uint(p, UINT32_MAX, &id, "the message id"));
    bc_dbc_message *m = message_of(p, id);
    if (m)
        m->unsupported = "extended multiplexing (SG_MUL_VAL_) is not supported";
    while (!tok_punct(&p->t, ';')) {
        if (p->t.type == T_EOF)
            return fail(p, -EINVAL, line, "SG_MUL_VAL_ statement has no terminating ';'");
        TRY(advance(p));
    }
    return advance(p);
}

static int parse_top(parser *p)
{
    const tok *t = &p->t;
    unsigned line = t->line;
    if (tok_is(t, "VERSION")) {
        TRY(advance(p));
        if (t->type != T_STR)
            return expected(p, "the version string after VERSION");
        snprintf(p->db->version, sizeof p->db->version, "%.*s", (int)t->n, t->s);
        return advance(p);
    }
    if (tok_is(t, "NS_")) { /* the new-symbols list: indented names */
        TRY(advance(p));
        TRY(expect_punct(p, ':', "':' after NS_"));
        while (t->type == T_IDENT && (t->line == line || !t->col0))
            TRY(advance(p));
        return 0;
    }
    if (tok_is(t, "BS_")) { /* bit timing, obsolete: "BS_: [baudrate : btr1 , btr2]" */
        TRY(advance(p));
        TRY(expect_punct(p, ':', "':' after BS_"));
        while (t->line == line && (t->type == T_NUM || tok_punct(t, ':') || tok_punct(t, ',')))
            TRY(advance(p));
        return 0;
    }
    if (tok_is(t, "BU_")) {
        TRY(advance(p));
        TRY(expect_punct(p, ':', "':' after BU_"));
        while ((t->type == T_IDENT && !in_words(t, KEYWORDS)) || tok_punct(t, ','))
            TRY(advance(p));
        return 0;
    }
    if (tok_is(t, "BO_"))
        return parse_message(p);
    if (tok_is(t, "SIG_VALTYPE_"))
        return parse_valtype(p);
    if (tok_is(t, "SG_MUL_VAL_"))
        return parse_mul_val(p);
    if (in_words(t, SKIPPED))
        return skip_statement(p);
    if (tok_is(t, "SG_"))
        return fail(p, -EINVAL, line, "SG_ outside a message (expected after a BO_ line)");
    return expected(p, "a DBC keyword (VERSION, NS_, BS_, BU_, BO_, SG_, CM_, BA_DEF_, BA_, "
                       "VAL_, SIG_VALTYPE_, ...)");
}

int bc_dbc_parse(const char *text, size_t len, const char *name, bc_dbc *ret, char *err,
                 size_t errlen)
{
    parser p;
    memset(&p, 0, sizeof p);
    p.name = name ? name : "(dbc)";
    p.err = err;
    p.errlen = err ? errlen : 0;
    if (p.errlen > 0)
        err[0] = '\0';
    if (!text)
        len = 0;
    if (len >= 3 && memcmp(text, "\xEF\xBB\xBF", 3) == 0) {
        text += 3;
        len -= 3;
    }
    p.p = p.line_start = text;
    p.end = text + len;
    p.line = 1;
    p.db = calloc(1, sizeof *p.db);
    if (!p.db)
        return fail(&p, -ENOMEM, 0, "no memory for the database (%zu bytes)", sizeof *p.db);
    int rc = advance(&p);
    while (rc == 0 && p.t.type != T_EOF)
        rc = parse_top(&p);
    if (rc == 0)
        memcpy(ret, p.db, sizeof *p.db);
    free(p.db);
    return rc;
}

int bc_dbc_read(const char *path, bc_dbc *ret, char *err, size_t errlen)
{
    char *buf = NULL;
    size_t n = 0;
    int rc = bc__file_slurp(path, MAX_FILE_BYTES, &buf, &n, err, errlen);
    if (rc < 0)
        return rc;
    rc = bc_dbc_parse(buf, n, path, ret, err, errlen);
    free(buf);
    return rc;
}
