#include "args.h"

#include "ddsio/dds.h"
#include "ddsio/dds_security.h"
#include "physics/pipe.h"

#include <errno.h>
#include <fcntl.h>
#include <libgen.h>
#include <math.h>
#include <stdarg.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

void bc_args_error(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "bcurve %s: ", cmd);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

int bc_args_number(const char *cmd, const char *option, const char *text, double *ret)
{
    char *end = NULL;
    errno = 0;
    double v = strtod(text, &end);
    if (end == text || *end != '\0' || errno == ERANGE || !isfinite(v)) {
        bc_args_error(cmd, "%s: '%s' is not a number", option, text);
        return -1;
    }
    *ret = v;
    return 0;
}

int bc_args_number_in(const char *cmd, const char *option, const char *text, double lo, double hi,
                      double *ret)
{
    double v;
    if (bc_args_number(cmd, option, text, &v) < 0)
        return -1;
    if (v < lo || v > hi) {
        bc_args_error(cmd, "%s: %s is outside %g..%g", option, text, lo, hi);
        return -1;
    }
    *ret = v;
    return 0;
}

int bc_args_is_help(const char *arg)
{
    return strcmp(arg, "--help") == 0 || strcmp(arg, "-h") == 0;
}

int bc_args_match(const char *cmd, int argc, char **argv, int *i, const char *option,
                  const char **ret_value)
{
    const char *arg = argv[*i];
    size_t n = strlen(option);
    if (strncmp(arg, option, n) != 0)
        return 0;
    if (arg[n] == '=') {
        *ret_value = arg + n + 1;
        return 1;
    }
    if (arg[n] != '\0')
        return 0;
    if (*i + 1 >= argc) {
        bc_args_error(cmd, "%s needs a value", option);
        return -1;
    }
    *i += 1;
    *ret_value = argv[*i];
    return 1;
}

int bc_args_whole_in(const char *cmd, const char *option, const char *text, double lo, double hi,
                     long *ret)
{
    double v;
    if (bc_args_number_in(cmd, option, text, lo, hi, &v) < 0)
        return -1;
    if (v != floor(v)) {
        bc_args_error(cmd, "%s: '%s' is not a whole number", option, text);
        return -1;
    }
    *ret = (long)v;
    return 0;
}

int bc_args_seed(const char *cmd, const char *option, const char *text, unsigned long long *ret)
{
    char *end = NULL;
    errno = 0;
    unsigned long long s = strtoull(text, &end, 10);
    if (!text[0] || text[0] == '-' || text[0] == '+' || errno || *end ||
        s > 9223372036854775807ull) {
        bc_args_error(cmd, "%s: '%s' is not a whole number 0..2^63-1", option, text);
        return -1;
    }
    *ret = s;
    return 0;
}

int bc_args_brake_mode(const char *cmd, const char *option, const char *text, int *ret_mode)
{
    bc_brake_mode m;
    if (bc_brake_mode_from_name(text, &m) < 0) {
        bc_args_error(cmd, "%s: '%s' is not emergency or service", option, text);
        return -1;
    }
    *ret_mode = (int)m;
    return 0;
}

int bc_args_set(const char *cmd, const char *option, const char *text, const char **sets, size_t *n,
                size_t max)
{
    const char *eq = strchr(text, '=');
    if (!eq || eq == text) {
        bc_args_error(cmd, "%s: '%s' is not KEY=VALUE", option, text);
        return -1;
    }
    if (*n >= max) {
        bc_args_error(cmd, "%s: more than %zu overrides", option, max);
        return -1;
    }
    sets[(*n)++] = text;
    return 0;
}

void bc_args_xml_text(FILE *out, const char *s)
{
    for (; *s; s++) {
        switch (*s) {
        case '<':
            fputs("&lt;", out);
            break;
        case '>':
            fputs("&gt;", out);
            break;
        case '&':
            fputs("&amp;", out);
            break;
        case '"':
            fputs("&quot;", out);
            break;
        default:
            fputc(*s, out);
        }
    }
}

/* --- the option table ---------------------------------------------------- */

static void *field_of(void *args, size_t off)
{
    return (char *)args + off;
}

static int takes_value(const bc_opt *o)
{
    return o->kind != BC_OPT_FLAG && o->kind != BC_OPT_CLEAR &&
           !(o->kind == BC_OPT_FN && (o->flags & BC_OPT_NOVALUE));
}

/* Store the value of o given as opt (its name or alias; val NULL for a
 * flag); 0 or -1 after an error naming opt. */
static int store(const char *cmd, const bc_opt *o, const char *opt, const char *val, void *args)
{
    void *f = field_of(args, o->off);
    double x;
    long w;
    switch (o->kind) {
    case BC_OPT_FLAG:
    case BC_OPT_CLEAR: {
        int v = o->kind == BC_OPT_FLAG;
        memcpy(f, &v, sizeof v);
        return 0;
    }
    case BC_OPT_STR:
        if (o->hi > 0 && (strlen(val) < (size_t)o->lo || strlen(val) > (size_t)o->hi)) {
            bc_args_error(cmd, "%s: '%s' is not %g..%g characters", opt, val, o->lo, o->hi);
            return -1;
        }
        memcpy(f, &val, sizeof val);
        return 0;
    case BC_OPT_IN:
    case BC_OPT_OUT:
    case BC_OPT_OUTDIR:
        memcpy(f, &val, sizeof val);
        return 0;
    case BC_OPT_NUM:
        if (bc_args_number_in(cmd, opt, val, o->lo, o->hi, &x) < 0)
            return -1;
        if ((o->flags & BC_OPT_LO_OPEN) && x == o->lo) {
            bc_args_error(cmd, "%s: %s must be greater than %g", opt, val, o->lo);
            return -1;
        }
        memcpy(f, &x, sizeof x);
        return 0;
    case BC_OPT_WHOLE:
    case BC_OPT_INT:
        if (bc_args_whole_in(cmd, opt, val, o->lo, o->hi, &w) < 0)
            return -1;
        if (o->kind == BC_OPT_WHOLE) {
            memcpy(f, &w, sizeof w);
        } else {
            int iv = (int)w;
            memcpy(f, &iv, sizeof iv);
        }
        return 0;
    case BC_OPT_BRAKE: {
        int mode;
        if (bc_args_brake_mode(cmd, opt, val, &mode) < 0)
            return -1;
        bc_brake_mode m = (bc_brake_mode)mode;
        memcpy(f, &m, sizeof m);
        return 0;
    }
    case BC_OPT_SET: {
        size_t *n = field_of(args, o->off2);
        return bc_args_set(cmd, opt, val, (const char **)f, n, (size_t)o->hi);
    }
    case BC_OPT_FN:
        return o->fn(cmd, opt, val, args);
    case BC_OPT_DOC:
        break;
    }
    return -1;
}

/* The row argv[*i] names (value taken), or NULL; *ret_bad after an error. */
static const bc_opt *match(const bc_cmd_spec *spec, int argc, char **argv, int *i,
                           const char **ret_name, const char **ret_val, int *ret_bad)
{
    for (size_t k = 0; k < spec->n_opts; k++) {
        const bc_opt *o = &spec->opts[k];
        if (o->kind == BC_OPT_DOC)
            continue;
        const char *names[2] = {o->name, o->alias};
        for (int n = 0; n < 2 && names[n]; n++) {
            *ret_name = names[n];
            if (!takes_value(o)) {
                if (strcmp(argv[*i], names[n]) == 0)
                    return o;
                continue;
            }
            int m = bc_args_match(spec->name, argc, argv, i, names[n], ret_val);
            if (m < 0)
                *ret_bad = 1;
            if (m != 0)
                return o;
        }
    }
    return NULL;
}

/* Every BC_OPT_OUT / BC_OPT_OUTDIR given: writable before the work. */
static int check_outputs(const bc_cmd_spec *spec, void *args, unsigned long long given)
{
    for (size_t k = 0; k < spec->n_opts; k++) {
        const bc_opt *o = &spec->opts[k];
        if (!((given >> k) & 1u) || (o->kind != BC_OPT_OUT && o->kind != BC_OPT_OUTDIR))
            continue;
        const char *path;
        memcpy(&path, field_of(args, o->off), sizeof path);
        int rc = o->kind == BC_OPT_OUT ? bc_out_check(spec->name, o->name, path)
                                       : bc_out_check_dir(spec->name, o->name, path);
        if (rc < 0)
            return -1;
    }
    return 0;
}

static int check_required(const bc_cmd_spec *spec, unsigned long long given)
{
    char missing[512] = "";
    size_t len = 0;
    int n = 0;
    for (size_t k = 0; k < spec->n_opts; k++) {
        const bc_opt *o = &spec->opts[k];
        if (!(o->flags & BC_OPT_REQUIRED) || o->kind == BC_OPT_DOC || ((given >> k) & 1u))
            continue;
        int w = snprintf(missing + len, sizeof missing - len, "%s%s", n ? ", " : "", o->name);
        if (w > 0 && (size_t)w < sizeof missing - len)
            len += (size_t)w;
        n++;
    }
    if (n == 0)
        return 0;
    bc_args_error(spec->name, "%s %s required (try 'bcurve %s --help')", missing,
                  n > 1 ? "are" : "is", spec->name);
    return -1;
}

int bc_args_parse(const bc_cmd_spec *spec, int argc, char **argv, void *args)
{
    unsigned long long given = 0;
    for (int i = 1; i < argc; i++) {
        if (bc_args_is_help(argv[i])) {
            bc_args_help(spec, stdout);
            return bc_stdout_finish(spec->name) < 0 ? BC_EXIT_FAILURE : BC_EXIT_OK;
        }
    }
    for (int i = 1; i < argc; i++) {
        const char *arg = argv[i];
        if (arg[0] != '-' || arg[1] == '\0') {
            if (!spec->positional) {
                bc_args_error(spec->name, "unexpected argument '%s' (try 'bcurve %s --help')", arg,
                              spec->name);
                return BC_EXIT_USAGE;
            }
            if (spec->positional(spec->name, arg, args) < 0)
                return BC_EXIT_USAGE;
            continue;
        }
        const char *val = NULL, *spelled = NULL;
        int bad = 0;
        const bc_opt *o = match(spec, argc, argv, &i, &spelled, &val, &bad);
        if (bad)
            return BC_EXIT_USAGE;
        if (!o) {
            bc_args_error(spec->name, "unknown option '%s' (try 'bcurve %s --help')", arg,
                          spec->name);
            return BC_EXIT_USAGE;
        }
        unsigned long long bit = 1ull << (size_t)(o - spec->opts);
        if ((o->flags & BC_OPT_ONCE) && (given & bit)) {
            bc_args_error(spec->name, "%s given twice", o->name);
            return BC_EXIT_USAGE;
        }
        if (store(spec->name, o, spelled, val, args) < 0)
            return BC_EXIT_USAGE;
        given |= bit;
    }
    if (check_required(spec, given) < 0)
        return BC_EXIT_USAGE;
    if (spec->check && spec->check(spec, args, given) < 0)
        return BC_EXIT_USAGE;
    if (check_outputs(spec, args, given) < 0)
        return BC_EXIT_FAILURE;
    return BC_ARGS_CONTINUE;
}

int bc_args_given(const bc_cmd_spec *spec, unsigned long long given, const char *name)
{
    for (size_t k = 0; k < spec->n_opts; k++)
        if (strcmp(spec->opts[k].name, name) == 0)
            return (int)((given >> k) & 1u);
    return 0;
}

/* "  --name META" padded to the help column, then the help lines. */
static void help_row(FILE *out, const bc_opt *o, int col)
{
    char head[96];
    snprintf(head, sizeof head, "  %s%s%s", o->name, o->meta ? " " : "", o->meta ? o->meta : "");
    int w = (int)strlen(head);
    fputs(head, out);
    const char *h = o->help ? o->help : "";
    if (w + 1 > col) {
        fputc('\n', out);
        w = 0;
    }
    fprintf(out, "%*s", col - w, "");
    for (; *h; h++) {
        fputc(*h, out);
        if (*h == '\n' && h[1])
            fprintf(out, "%*s", col, "");
    }
    if (o->alias)
        fprintf(out, "\n%*s(also accepted: %s)", col, "", o->alias);
    fputc('\n', out);
}

void bc_args_help(const bc_cmd_spec *spec, FILE *out)
{
    int col = 0;
    for (size_t k = 0; k < spec->n_opts; k++) {
        const bc_opt *o = &spec->opts[k];
        int w = 2 + (int)strlen(o->name) + (o->meta ? 1 + (int)strlen(o->meta) : 0) + 2;
        if (!(o->flags & BC_OPT_HIDDEN) && w > col && w <= 28)
            col = w;
    }
    fprintf(out, "%s\n%s\n", spec->usage, spec->about);
    for (int req = 1; req >= 0; req--) {
        int first = 1;
        for (size_t k = 0; k < spec->n_opts; k++) {
            const bc_opt *o = &spec->opts[k];
            int listed = (o->flags & (BC_OPT_REQUIRED | BC_OPT_LISTED_REQUIRED)) != 0;
            if ((o->flags & BC_OPT_HIDDEN) || listed != req)
                continue;
            if (first)
                fputs(req ? "required:\n" : "options:\n", out);
            first = 0;
            help_row(out, o, col);
        }
    }
    bc_opt help = {"--help", NULL, BC_OPT_FLAG, 0, 0, 0, 0, 0, NULL, NULL, "this text"};
    help_row(out, &help, col);
    if (spec->tail)
        fprintf(out, "\n%s", spec->tail);
}

/* --- outputs -------------------------------------------------------------- */

static void dir_of(const char *path, char *buf, size_t len)
{
    snprintf(buf, len, "%s", path);
    char *d = dirname(buf);
    if (d != buf)
        memmove(buf, d, strlen(d) + 1);
}

int bc_out_check(const char *cmd, const char *option, const char *path)
{
    struct stat st;
    char dir[4096];
    if (strcmp(path, "-") == 0)
        return 0;
    if (path[0] == '\0') {
        bc_args_error(cmd, "%s: cannot write '': empty path", option);
        return -1;
    }
    if (stat(path, &st) == 0) {
        if (S_ISDIR(st.st_mode)) {
            bc_args_error(cmd, "%s: cannot write '%s': it is a directory", option, path);
            return -1;
        }
        if (access(path, W_OK) != 0) {
            bc_args_error(cmd, "%s: cannot write '%s': %s", option, path, strerror(errno));
            return -1;
        }
        return 0; /* written in place, or by a rename when its folder allows */
    }
    dir_of(path, dir, sizeof dir);
    if (stat(dir, &st) != 0) {
        bc_args_error(cmd, "%s: cannot write '%s': %s", option, path, strerror(errno));
        return -1;
    }
    if (!S_ISDIR(st.st_mode)) {
        bc_args_error(cmd, "%s: cannot write '%s': '%s' is not a directory", option, path, dir);
        return -1;
    }
    if (access(dir, W_OK | X_OK) != 0) {
        bc_args_error(cmd, "%s: cannot write '%s': directory '%s': %s", option, path, dir,
                      strerror(errno));
        return -1;
    }
    return 0;
}

int bc_out_check_dir(const char *cmd, const char *option, const char *path)
{
    struct stat st;
    char parent[4096];
    if (path[0] == '\0') {
        bc_args_error(cmd, "%s: cannot write into '': empty path", option);
        return -1;
    }
    if (stat(path, &st) == 0) {
        if (!S_ISDIR(st.st_mode)) {
            bc_args_error(cmd, "%s: cannot write into '%s': not a directory", option, path);
            return -1;
        }
        if (access(path, W_OK | X_OK) != 0) {
            bc_args_error(cmd, "%s: cannot write into '%s': %s", option, path, strerror(errno));
            return -1;
        }
        return 0;
    }
    dir_of(path, parent, sizeof parent);
    errno = 0;
    if (stat(parent, &st) != 0 || !S_ISDIR(st.st_mode) || access(parent, W_OK | X_OK) != 0) {
        bc_args_error(cmd, "%s: cannot create '%s': %s", option, path,
                      errno ? strerror(errno) : "its parent is not a directory");
        return -1;
    }
    return 0;
}

int bc_out_open(bc_out *o, const char *cmd, const char *option, const char *path)
{
    struct stat st;
    memset(o, 0, sizeof *o);
    o->path = path;
    if (strcmp(path, "-") == 0) {
        o->f = stdout;
        o->to_stdout = 1;
        return 0;
    }
    char dir[4096];
    dir_of(path, dir, sizeof dir);
    /* in place: not a regular file, or one in a folder we may not add to */
    int in_place = lstat(path, &st) == 0 && (!S_ISREG(st.st_mode) || access(dir, W_OK) != 0);
    if (in_place) {
        o->f = fopen(path, "w");
    } else {
        int n = snprintf(o->tmp, sizeof o->tmp, "%s.tmp-XXXXXX", path);
        int fd = n > 0 && (size_t)n < sizeof o->tmp ? mkstemp(o->tmp) : (errno = ENAMETOOLONG, -1);
        if (fd >= 0) {
            /* the permissions a plain fopen would give (0666 less umask) */
            mode_t um = umask(0);
            umask(um);
            if (fchmod(fd, 0666 & ~um) != 0 || !(o->f = fdopen(fd, "w"))) {
                int e = errno;
                close(fd);
                unlink(o->tmp);
                errno = e;
            }
        }
        if (!o->f)
            o->tmp[0] = '\0';
    }
    if (!o->f) {
        bc_args_error(cmd, "%s: cannot write '%s': %s", option, path, strerror(errno));
        return -1;
    }
    return 0;
}

int bc_out_close(bc_out *o, const char *cmd, const char *option)
{
    if (!o->f)
        return 0;
    int e = 0;
    if (fflush(o->f) != 0 || ferror(o->f))
        e = errno ? errno : EIO;
    if (!o->to_stdout && fclose(o->f) != 0 && e == 0)
        e = errno ? errno : EIO;
    o->f = NULL;
    if (e == 0 && o->tmp[0] && rename(o->tmp, o->path) != 0)
        e = errno;
    if (e != 0) {
        if (o->tmp[0])
            unlink(o->tmp);
        o->tmp[0] = '\0';
        bc_args_error(cmd, "%s: error writing '%s': %s", option, o->path, strerror(e));
        return -1;
    }
    o->tmp[0] = '\0';
    return 0;
}

void bc_out_abort(bc_out *o)
{
    if (o->f && !o->to_stdout)
        fclose(o->f);
    o->f = NULL;
    if (o->tmp[0])
        unlink(o->tmp);
    o->tmp[0] = '\0';
}

int bc_stdout_finish(const char *cmd)
{
    errno = 0;
    if (fflush(stdout) != 0 || ferror(stdout)) {
        bc_args_error(cmd, "standard output: write error: %s", strerror(errno ? errno : EIO));
        return -1;
    }
    return 0;
}

/* --- progress ------------------------------------------------------------- */

static double mono_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

void bc_progress_init(bc_progress *p, const char *cmd, const char *unit, int quiet, int log_lines)
{
    memset(p, 0, sizeof *p);
    p->cmd = cmd;
    p->unit = unit;
    p->tty = isatty(STDERR_FILENO);
    p->enabled = !quiet && (p->tty || log_lines);
    p->start_s = p->last_s = mono_s();
}

void bc_progress_cb(void *ctx, long long done, long long total)
{
    bc_progress *p = ctx;
    if (!p->enabled)
        return;
    double now = mono_s();
    if (done < total && now - p->last_s < (p->tty ? 1.0 : 10.0))
        return;
    p->last_s = now;
    double el = now - p->start_s;
    double rate = el > 0.0 ? (double)done / el : 0.0;
    long eta = rate > 0.0 ? lround((double)(total - done) / rate) : 0;
    fprintf(stderr, "%sbcurve %s: %lld/%lld %s (%.1f %%), %.1f %s/s, ETA %ld:%02ld:%02ld%s",
            p->tty ? "\r" : "", p->cmd, done, total, p->unit,
            total ? 100.0 * (double)done / (double)total : 100.0, rate, p->unit, eta / 3600,
            eta / 60 % 60, eta % 60, p->tty ? " " : "\n");
    p->shown = p->tty;
}

void bc_progress_end(bc_progress *p)
{
    if (p->shown)
        fputc('\n', stderr);
    p->shown = 0;
}

int bc_args_dds_security(const char *cmd, const char *dir, struct bc_dds_config *cfg)
{
    static bc_dds_security sec; /* one identity per process */
    char err[BC_DDS_SECURITY_PATH_MAX + 200];
    if (dir == NULL)
        return 0;
    if (bc_dds_config_secure(cfg, dir, &sec, err, sizeof err) < 0) {
        bc_args_error(cmd, "--security %s: %s", dir, err);
        return -1;
    }
    return 0;
}

void bc_args_on_stop_signals(void (*handler)(int))
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = handler;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}
