/* Measured-run CSV v1 reader (docs/formats.md section 1; the rules and the room
 * the format leaves are decided in measured_csv.h). One pass over the text,
 * line by line; the rows go into an array grown geometrically (a run at
 * 1 kHz for 100 s is 100k rows), everything else into the result struct.
 * Numbers are converted by strtod after a grammar check, so the result does
 * not depend on anything but the text as long as LC_NUMERIC is "C" (the
 * default of a program that never calls setlocale). */
#include "io/measured_csv.h"
#include "io/slurp.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define NUM_TEXT_MAX 128 /* longest number cell converted */
#define QUOTE_MAX 40     /* longest excerpt of the input quoted in a message */

static const char *const col_names[BC_MEASURED_COLS] = {
    "t_s", "v_mps", "s_m", "a_mps2", "p_bc_bar", "p_bp_bar", "brake_demand", "emergency",
};

typedef struct parser {
    const char *name;
    char *err;
    size_t errlen;
    size_t line;      /* current line, 1-based */
    size_t prev_line; /* line of the previous row */
    const char *prev_t_text;
    size_t prev_t_len;
    char sep;                            /* cell separator: ',', ';' or '\t' (from the header) */
    size_t n_cols;                       /* header columns */
    int col_of[BC_MEASURED_MAX_COLUMNS]; /* header column -> bc_measured_col, or -1 */
    bc_measured_run run;
} parser;

static int fail(parser *p, int rc, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

static int fail(parser *p, int rc, const char *fmt, ...)
{
    if (p->errlen == 0)
        return rc;
    int n = snprintf(p->err, p->errlen, "%s:%zu: ", p->name, p->line);
    if (n >= 0 && (size_t)n < p->errlen) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(p->err + n, p->errlen - (size_t)n, fmt, ap);
        va_end(ap);
    }
    return rc;
}

static int is_space(char c)
{
    return c == ' ' || c == '\t';
}

static int is_digit(char c)
{
    return c >= '0' && c <= '9';
}

/* Trim spaces and tabs from both ends of s[0..*n). */
static const char *trim(const char *s, size_t *n)
{
    while (*n > 0 && is_space(s[0])) {
        s++;
        (*n)--;
    }
    while (*n > 0 && is_space(s[*n - 1]))
        (*n)--;
    return s;
}

/* Length of an excerpt to quote: at most QUOTE_MAX bytes. */
static int qlen(size_t n)
{
    return (int)(n > QUOTE_MAX ? QUOTE_MAX : n);
}

static const char *qdots(size_t n)
{
    return n > QUOTE_MAX ? "..." : "";
}

/* [+-]digits[.digits][(e|E)[+-]digits], with at least one mantissa digit. */
static int number_text_ok(const char *s, size_t n)
{
    size_t i = 0, digits = 0;
    if (i < n && (s[i] == '+' || s[i] == '-'))
        i++;
    while (i < n && is_digit(s[i])) {
        i++;
        digits++;
    }
    if (i < n && s[i] == '.') {
        i++;
        while (i < n && is_digit(s[i])) {
            i++;
            digits++;
        }
    }
    if (digits == 0)
        return 0;
    if (i < n && (s[i] == 'e' || s[i] == 'E')) {
        size_t exp_digits = 0;
        i++;
        if (i < n && (s[i] == '+' || s[i] == '-'))
            i++;
        while (i < n && is_digit(s[i])) {
            i++;
            exp_digits++;
        }
        if (exp_digits == 0)
            return 0;
    }
    return i == n;
}

/* The first line: "# measured run v1". s/n is the whole line. */
static int parse_version(parser *p, const char *s, size_t n)
{
    static const char want[] = "measured run v1";
    static const char prefix[] = "measured run ";
    size_t k = 1; /* past '#' */
    while (k < n && is_space(s[k]))
        k++;
    size_t rest_n = n - k;
    const char *rest = trim(s + k, &rest_n);
    if (rest_n == sizeof want - 1 && memcmp(rest, want, rest_n) == 0)
        return 0;
    if (rest_n > sizeof prefix - 1 && memcmp(rest, prefix, sizeof prefix - 1) == 0)
        return fail(p, -EINVAL, "unsupported format version '%.*s%s' (this reader knows v1)",
                    qlen(rest_n - (sizeof prefix - 1)), rest + sizeof prefix - 1,
                    qdots(rest_n - (sizeof prefix - 1)));
    return fail(p, -EINVAL, "the first comment must be '# measured run v1', found '%.*s%s'",
                qlen(n), s, qdots(n));
}

/* Append word w/wn to value v (capacity BC_MEASURED_VALUE_MAX). */
static int value_append(parser *p, bc_measured_meta *m, const char *w, size_t wn)
{
    size_t len = strlen(m->value);
    size_t sep = len > 0 ? 1 : 0;
    if (len + sep + wn >= BC_MEASURED_VALUE_MAX)
        return fail(p, -ENOSPC, "metadata value of '%s' longer than %d characters", m->key,
                    BC_MEASURED_VALUE_MAX - 1);
    if (sep)
        m->value[len++] = ' ';
    memcpy(m->value + len, w, wn);
    m->value[len + wn] = '\0';
    return 0;
}

/* A comment line s/n (s[0] == '#'): metadata when its first word is
 * key=... with a non-empty key. */
static int parse_comment(parser *p, const char *s, size_t n)
{
    bc_measured_run *r = &p->run;
    bc_measured_meta *cur = NULL;
    size_t i = 1;
    int first = 1;
    for (;;) {
        while (i < n && is_space(s[i]))
            i++;
        if (i >= n)
            return 0;
        const char *w = s + i;
        while (i < n && !is_space(s[i]))
            i++;
        size_t wn = (size_t)(s + i - w);
        const char *eq = memchr(w, '=', wn);
        if (first && !(eq && eq > w))
            return 0; /* a plain comment: the first word is not key=... */
        first = 0;
        if (eq && eq > w) {
            size_t kn = (size_t)(eq - w);
            if (r->n_meta >= BC_MEASURED_MAX_META)
                return fail(p, -ENOSPC, "more than %d metadata pairs in the file",
                            BC_MEASURED_MAX_META);
            if (kn >= BC_MEASURED_KEY_MAX)
                return fail(p, -ENOSPC, "metadata key '%.*s%s' longer than %d characters", qlen(kn),
                            w, qdots(kn), BC_MEASURED_KEY_MAX - 1);
            cur = &r->meta[r->n_meta++];
            memcpy(cur->key, w, kn);
            cur->key[kn] = '\0';
            cur->value[0] = '\0';
            w = eq + 1;
            wn -= kn + 1;
            if (wn == 0)
                continue;
        }
        int rc = value_append(p, cur, w, wn);
        if (rc < 0)
            return rc;
    }
}

/* The separator of the file: the most frequent of ',', ';' and tab in the
 * header line (',' on a tie or when there is none). */
static char header_separator(const char *s, size_t n)
{
    size_t comma = 0, semi = 0, tab = 0;
    for (size_t i = 0; i < n; i++) {
        comma += s[i] == ',';
        semi += s[i] == ';';
        tab += s[i] == '\t';
    }
    if (semi > comma && semi >= tab)
        return ';';
    if (tab > comma && tab > semi)
        return '\t';
    return ',';
}

/* Spellings of the unit accepted after a known column's name. */
static const char *const col_units[BC_MEASURED_COLS][5] = {
    {"s", NULL},      {"m/s", "mps", NULL},
    {"m", NULL},      {"m/s^2", "m/s2", "m/s\xC2\xB2", "mps2", NULL},
    {"bar", NULL},    {"bar", NULL},
    {"1", "-", NULL}, {"1", "-", "0/1", NULL},
};

/* Split a header cell c/cn into its name and an optional unit in brackets
 * after it: "t_s [s]", "v_mps (m/s)". *un is 0 without a unit; a cell whose
 * rest is not one bracketed unit is all name. */
static void split_unit(const char *c, size_t cn, size_t *nn, const char **u, size_t *un)
{
    size_t i = 0;
    while (i < cn && !is_space(c[i]) && c[i] != '[' && c[i] != '(')
        i++;
    *nn = cn;
    *u = NULL;
    *un = 0;
    size_t k = i;
    while (k < cn && is_space(c[k]))
        k++;
    if (i == 0 || k >= cn || (c[k] != '[' && c[k] != '('))
        return;
    char close = c[k] == '[' ? ']' : ')';
    if (c[cn - 1] != close || memchr(c + k + 1, close, cn - k - 2) != NULL)
        return;
    size_t uo = k + 1, ul = cn - 1 - uo;
    const char *ut = trim(c + uo, &ul);
    *nn = i;
    *u = ut;
    *un = ul;
}

static int unit_ok(int k, const char *u, size_t un)
{
    if (un == 0)
        return 1;
    for (int j = 0; col_units[k][j]; j++)
        if (strlen(col_units[k][j]) == un && memcmp(col_units[k][j], u, un) == 0)
            return 1;
    return 0;
}

/* "; the header found: 'text'" for a message about a header s/n. */
static const char *header_found(const char *s, size_t n, char *buf, size_t len)
{
    size_t tn = n;
    const char *t = trim(s, &tn);
    snprintf(buf, len, "; the header found: '%.*s%s'", tn > 160 ? 160 : (int)tn, t,
             tn > 160 ? "..." : "");
    return buf;
}

static int parse_header(parser *p, const char *s, size_t n)
{
    bc_measured_run *r = &p->run;
    int seen_at[BC_MEASURED_MAX_COLUMNS];
    size_t name_len[BC_MEASURED_MAX_COLUMNS];
    p->sep = header_separator(s, n);
    r->separator = p->sep;
    size_t i = 0;
    for (;;) {
        const char *c = s + i;
        while (i < n && s[i] != p->sep)
            i++;
        size_t cn = (size_t)(s + i - c);
        c = trim(c, &cn);
        size_t col = p->n_cols;
        if (col >= BC_MEASURED_MAX_COLUMNS)
            return fail(p, -ENOSPC, "header has more than %d columns", BC_MEASURED_MAX_COLUMNS);
        if (cn == 0)
            return fail(p, -EINVAL, "header column %zu has an empty name", col + 1);
        if (cn >= BC_MEASURED_NAME_MAX)
            return fail(p, -ENOSPC, "header column %zu: name '%.*s%s' longer than %d characters",
                        col + 1, qlen(cn), c, qdots(cn), BC_MEASURED_NAME_MAX - 1);
        size_t nn, un;
        const char *u;
        split_unit(c, cn, &nn, &u, &un);
        for (size_t k = 0; k < col; k++) {
            /* names are kept in unknown[] or col_names[]: compare the text */
            const char *other =
                p->col_of[k] >= 0 ? col_names[p->col_of[k]] : r->unknown[seen_at[k]];
            if (name_len[k] == nn && memcmp(other, c, nn) == 0)
                return fail(p, -EINVAL, "header column '%.*s' appears twice (columns %zu and %zu)",
                            (int)nn, c, k + 1, col + 1);
        }
        p->col_of[col] = -1;
        for (int k = 0; k < BC_MEASURED_COLS; k++)
            if (strlen(col_names[k]) == nn && memcmp(col_names[k], c, nn) == 0)
                p->col_of[col] = k;
        if (p->col_of[col] >= 0) {
            int k = p->col_of[col];
            if (!unit_ok(k, u, un))
                return fail(p, -EINVAL,
                            "header column %zu '%.*s': unit '%.*s' is not that of %s (%s)", col + 1,
                            qlen(cn), c, qlen(un), u, col_names[k], col_units[k][0]);
            r->present |= 1u << k;
        } else {
            seen_at[col] = (int)r->n_unknown;
            memcpy(r->unknown[r->n_unknown], c, cn);
            r->unknown[r->n_unknown][cn] = '\0';
            r->n_unknown++;
        }
        name_len[col] = nn;
        p->n_cols++;
        if (i >= n)
            break;
        i++; /* past the separator */
    }
    for (int k = BC_MEASURED_T_S; k <= BC_MEASURED_V_MPS; k++) {
        if (!(r->present & (1u << k))) {
            char found[200];
            return fail(p, -EINVAL,
                        "header lacks the required column %s (t_s and v_mps are "
                        "required; a unit may follow in brackets: 't_s [s]')%s",
                        col_names[k], header_found(s, n, found, sizeof found));
        }
    }
    r->header_line = p->line;
    return 0;
}

static int grow_rows(parser *p)
{
    bc_measured_run *r = &p->run;
    if (r->n_rows < r->cap_rows)
        return 0;
    size_t cap = r->cap_rows ? 2 * r->cap_rows : 1024;
    if (cap < r->cap_rows || cap > SIZE_MAX / sizeof *r->rows)
        return fail(p, -ENOMEM, "too many rows (%zu)", r->n_rows);
    bc_measured_row *nr = realloc(r->rows, cap * sizeof *nr);
    if (!nr)
        return fail(p, -ENOMEM, "no memory for %zu rows", cap);
    r->rows = nr;
    r->cap_rows = cap;
    return 0;
}

static int is_nan_text(const char *c, size_t cn)
{
    return cn == 3 && (c[0] == 'N' || c[0] == 'n') && (c[1] == 'A' || c[1] == 'a') &&
           (c[2] == 'N' || c[2] == 'n');
}

/* Cell c/cn (trimmed) of header column `col`, known column k, into *ret
 * (NaN: empty or NaN, not measured). With ';' or tab as the separator a
 * ',' is a decimal point. */
static int parse_cell(parser *p, size_t col, int k, const char *c, size_t cn, double *ret)
{
    if (cn == 0 || is_nan_text(c, cn)) {
        *ret = NAN;
        return 0;
    }
    char buf[NUM_TEXT_MAX];
    if (cn < NUM_TEXT_MAX) {
        memcpy(buf, c, cn);
        buf[cn] = '\0';
        char *comma = p->sep != ',' ? memchr(buf, ',', cn) : NULL;
        if (comma)
            *comma = '.';
    }
    if (cn >= NUM_TEXT_MAX || !number_text_ok(buf, cn))
        return fail(p, -EINVAL,
                    "column %zu (%s): '%.*s%s' is not a number (expected a decimal "
                    "like -1.25 or 3e-2, or an empty cell or NaN)",
                    col + 1, col_names[k], qlen(cn), c, qdots(cn));
    double v = strtod(buf, NULL);
    if (!isfinite(v))
        return fail(p, -EINVAL, "column %zu (%s): '%.*s' is out of range of a double", col + 1,
                    col_names[k], (int)cn, c);
    if (k == BC_MEASURED_BRAKE_DEMAND && !(v >= 0.0 && v <= 1.0))
        return fail(p, -EINVAL, "column %zu (brake_demand): %s is outside 0..1", col + 1, buf);
    if (k == BC_MEASURED_EMERGENCY && v != 0.0 && v != 1.0)
        return fail(p, -EINVAL, "column %zu (emergency): %s is not 0 or 1", col + 1, buf);
    *ret = v;
    return 0;
}

static int parse_row(parser *p, const char *s, size_t n)
{
    bc_measured_run *r = &p->run;
    double v[BC_MEASURED_COLS];
    const char *t_text = NULL;
    size_t t_len = 0;
    for (int k = 0; k < BC_MEASURED_COLS; k++)
        v[k] = NAN;
    size_t i = 0, col = 0;
    for (;;) {
        const char *c = s + i;
        while (i < n && s[i] != p->sep)
            i++;
        size_t cn = (size_t)(s + i - c);
        if (col >= p->n_cols)
            return fail(p, -EINVAL,
                        "more than %zu cells (the header on line %zu has %zu "
                        "columns)",
                        p->n_cols, r->header_line, p->n_cols);
        int k = p->col_of[col];
        if (k >= 0) {
            c = trim(c, &cn);
            int rc = parse_cell(p, col, k, c, cn, &v[k]);
            if (rc < 0)
                return rc;
            if (k == BC_MEASURED_T_S) {
                t_text = c;
                t_len = cn;
            }
        }
        col++;
        if (i >= n)
            break;
        i++;
    }
    if (col < p->n_cols)
        return fail(p, -EINVAL, "%zu cells, the header on line %zu has %zu columns", col,
                    r->header_line, p->n_cols);
    if (isnan(v[BC_MEASURED_T_S])) { /* no time: the row cannot be placed */
        if (r->n_untimed++ == 0)
            r->first_untimed_line = p->line;
        return 0;
    }
    if (r->n_rows > 0 && v[BC_MEASURED_T_S] < r->rows[r->n_rows - 1].t_s)
        return fail(p, -EINVAL,
                    "t_s %.*s%s is less than %.*s%s on line %zu (t_s must not "
                    "decrease)",
                    qlen(t_len), t_text, qdots(t_len), qlen(p->prev_t_len), p->prev_t_text,
                    qdots(p->prev_t_len), p->prev_line);
    if (r->n_rows > 0 && v[BC_MEASURED_T_S] == r->rows[r->n_rows - 1].t_s) {
        /* a repeated stamp: one sample, the later row's values win */
        bc_measured_row *last = &r->rows[r->n_rows - 1];
        double *dst[BC_MEASURED_COLS] = {&last->t_s,          &last->v_mps,    &last->s_m,
                                         &last->a_mps2,       &last->p_bc_bar, &last->p_bp_bar,
                                         &last->brake_demand, &last->emergency};
        for (int k = 1; k < BC_MEASURED_COLS; k++)
            if (!isnan(v[k]))
                *dst[k] = v[k];
        if (r->n_repeated++ == 0)
            r->first_repeated_line = p->line;
        p->prev_line = p->line;
        return 0;
    }
    int rc = grow_rows(p);
    if (rc < 0)
        return rc;
    r->rows[r->n_rows++] = (bc_measured_row){v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]};
    p->prev_line = p->line;
    p->prev_t_text = t_text;
    p->prev_t_len = t_len;
    return 0;
}

int bc_measured_run_parse(const char *text, size_t len, const char *name, bc_measured_run *ret,
                          char *err, size_t errlen)
{
    parser *p = calloc(1, sizeof *p); /* about 20 KiB: not on the stack */
    if (!p) {
        if (err && errlen > 0)
            snprintf(err, errlen, "%s: no memory for the reader", name);
        return -ENOMEM;
    }
    p->name = name;
    p->err = err;
    p->errlen = err ? errlen : 0;
    if (p->errlen > 0)
        err[0] = '\0';
    enum { WANT_VERSION, WANT_HEADER, ROWS } state = WANT_VERSION;
    const char *s = text, *end = text + len;
    int rc = 0;
    if (len >= 3 && memcmp(s, "\xEF\xBB\xBF", 3) == 0)
        s += 3;
    while (rc == 0 && s < end) {
        const char *nl = memchr(s, '\n', (size_t)(end - s));
        const char *le = nl ? nl : end;
        size_t n = (size_t)(le - s);
        if (n > 0 && s[n - 1] == '\r')
            n--;
        p->line++;
        size_t tn = n;
        const char *t = trim(s, &tn);
        if (tn == 0) {
            /* blank: not a row */
        } else if (t[0] == '#') {
            if (state == WANT_VERSION) {
                rc = parse_version(p, t, tn);
                state = WANT_HEADER;
            } else {
                rc = parse_comment(p, t, tn);
            }
        } else if (state == WANT_VERSION) {
            rc = fail(p, -EINVAL, "expected '# measured run v1' as the first line, found '%.*s%s'",
                      qlen(tn), t, qdots(tn));
        } else if (state == WANT_HEADER) {
            rc = parse_header(p, s, n);
            state = ROWS;
        } else {
            rc = parse_row(p, s, n);
        }
        s = nl ? nl + 1 : end;
    }
    if (p->line == 0)
        p->line = 1; /* an empty text: its only line */
    if (rc == 0 && state == WANT_VERSION)
        rc = fail(p, -EINVAL, "no '# measured run v1' line: not a measured-run CSV");
    else if (rc == 0 && state == WANT_HEADER)
        rc = fail(p, -EINVAL, "no header line after the comments (expected e.g. 't_s,v_mps')");
    if (rc == 0)
        *ret = p->run;
    else
        free(p->run.rows);
    free(p);
    return rc;
}

int bc_measured_run_read(const char *path, bc_measured_run *ret, char *err, size_t errlen)
{
    char *buf = NULL;
    size_t n = 0;
    int rc = bc__file_slurp(path, BC_MEASURED_MAX_FILE_BYTES, &buf, &n, err, errlen);
    if (rc < 0)
        return rc;
    rc = bc_measured_run_parse(buf, n, path, ret, err, errlen);
    free(buf);
    return rc;
}

void bc_measured_run_free(bc_measured_run *run)
{
    free(run->rows);
    memset(run, 0, sizeof *run);
}

const char *bc_measured_col_name(bc_measured_col c)
{
    return (unsigned)c < BC_MEASURED_COLS ? col_names[c] : NULL;
}

int bc_measured_has(const bc_measured_run *run, bc_measured_col c)
{
    return (unsigned)c < BC_MEASURED_COLS && (run->present & (1u << c)) != 0;
}

double bc_measured_get(const bc_measured_row *r, bc_measured_col c)
{
    switch (c) {
    case BC_MEASURED_T_S:
        return r->t_s;
    case BC_MEASURED_V_MPS:
        return r->v_mps;
    case BC_MEASURED_S_M:
        return r->s_m;
    case BC_MEASURED_A_MPS2:
        return r->a_mps2;
    case BC_MEASURED_P_BC_BAR:
        return r->p_bc_bar;
    case BC_MEASURED_P_BP_BAR:
        return r->p_bp_bar;
    case BC_MEASURED_BRAKE_DEMAND:
        return r->brake_demand;
    case BC_MEASURED_EMERGENCY:
        return r->emergency;
    case BC_MEASURED_COLS:
        break;
    }
    return NAN;
}

const char *bc_measured_meta_get(const bc_measured_run *run, const char *key)
{
    for (size_t i = run->n_meta; i-- > 0;)
        if (strcmp(run->meta[i].key, key) == 0)
            return run->meta[i].value;
    return NULL;
}
