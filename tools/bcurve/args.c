#include "args.h"

#include "ddsio/dds.h"
#include "ddsio/dds_security.h"
#include "physics/pipe.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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
