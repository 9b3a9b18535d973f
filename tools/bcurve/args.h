/* Command-line helpers shared by the bcurve subcommands. Errors are one line
 * on stderr, "bcurve SUBCOMMAND: MESSAGE", and the subcommand exits with
 * BC_EXIT_USAGE. */
#ifndef BC_TOOLS_ARGS_H
#define BC_TOOLS_ARGS_H

#include <stddef.h>
#include <stdio.h>

#define BC_EXIT_OK 0
#define BC_EXIT_FAILURE 1 /* the computation failed (no stop, unreadable file) */
#define BC_EXIT_USAGE 2   /* wrong arguments */

/* Print "bcurve CMD: <formatted message>\n" on stderr. */
void bc_args_error(const char *cmd, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Parse a finite number from an option value; on failure prints
 * "bcurve CMD: OPTION: 'TEXT' is not a number" and returns -1, else 0. */
int bc_args_number(const char *cmd, const char *option, const char *text, double *ret);

/* Same, and require lo <= value <= hi (message names the range). */
int bc_args_number_in(const char *cmd, const char *option, const char *text, double lo, double hi,
                      double *ret);

/* --- the option table ---------------------------------------------------
 * Every subcommand describes its options in one table of bc_opt; one
 * parser (bc_args_parse) reads argv against it and one printer
 * (bc_args_help) writes the command's help from it, so that the help, the
 * parser and docs/cli.md cannot drift apart. An option has one canonical
 * spelling (name) and at most one old spelling still accepted (alias).
 * Values are stored at offsetof(ARGS, field) of the command's own argument
 * struct. To add an option: one row in the command's table. */
typedef enum {
    BC_OPT_FLAG,   /* no value; int field set to 1 */
    BC_OPT_CLEAR,  /* no value; int field set to 0 (--no-...) */
    BC_OPT_STR,    /* const char * field; hi > 0: lo..hi characters */
    BC_OPT_IN,     /* const char * field, a file to read */
    BC_OPT_OUT,    /* const char * field, a file to write; '-' = standard output;
                      checked before the work starts (bc_out_check) */
    BC_OPT_OUTDIR, /* const char * field, a directory to write into (created if
                      missing); checked before the work starts */
    BC_OPT_NUM,    /* double field in lo..hi (BC_OPT_LO_OPEN: lo excluded) */
    BC_OPT_WHOLE,  /* long field, a whole number in lo..hi */
    BC_OPT_INT,    /* int field, a whole number in lo..hi */
    BC_OPT_BRAKE,  /* bc_brake_mode field: emergency or service */
    BC_OPT_SET,    /* KEY=VALUE appended to const char *field[hi], count at off2 (size_t) */
    BC_OPT_FN,     /* fn(cmd, option, value, args) stores it; value NULL for a flag
                      (BC_OPT_NOVALUE) */
    BC_OPT_DOC,    /* help only: a line documenting a family of rows (never matched) */
} bc_opt_kind;

#define BC_OPT_REQUIRED 1u /* the command needs it (listed under "required:") */
#define BC_OPT_ONCE 2u     /* giving it twice is an error */
#define BC_OPT_LO_OPEN 4u  /* BC_OPT_NUM: lo itself is not allowed */
#define BC_OPT_HIDDEN 8u   /* not listed in the help (a BC_OPT_DOC row documents it) */
#define BC_OPT_NOVALUE 16u /* BC_OPT_FN: takes no value */
/* listed under "required:" but the command's check states the rule (one of several) */
#define BC_OPT_LISTED_REQUIRED 32u

/* option: the spelling given (name or alias), for messages. */
typedef int (*bc_opt_fn)(const char *cmd, const char *option, const char *value, void *args);

typedef struct bc_opt {
    const char *name;  /* canonical spelling, "--train" */
    const char *alias; /* an old spelling still accepted, or NULL */
    bc_opt_kind kind;
    size_t off;  /* offsetof the field in the command's argument struct */
    size_t off2; /* BC_OPT_SET: offsetof the size_t count */
    double lo, hi;
    unsigned flags;
    bc_opt_fn fn;     /* BC_OPT_FN */
    const char *meta; /* value name in the help ("FILE"), NULL for flags */
    const char *help; /* help text; '\n' starts a continuation line */
} bc_opt;

typedef struct bc_cmd_spec {
    const char *name;   /* "stop" */
    const char *usage;  /* the usage lines, each ending in '\n' */
    const char *about;  /* what the command does (paragraphs, ends in '\n') */
    const bc_opt *opts; /* the table */
    size_t n_opts;
    /* A non-option argument (also '-'); NULL: none allowed. 0 or -1 after
     * a one-line error. */
    int (*positional)(const char *cmd, const char *arg, void *args);
    /* After all arguments: cross-option rules; 0 or -1 after a one-line
     * error. given: bit k set when opts[k] was given (bc_args_given). */
    int (*check)(const struct bc_cmd_spec *spec, void *args, unsigned long long given);
    const char *tail; /* text after the options (exit codes), ends in '\n' */
} bc_cmd_spec;

/* Rows that several commands share (same name, range and meaning), for
 * an argument struct T with the field given. */
#define BC_OPT_ROW_TRAIN(T, field)                                                                 \
    {                                                                                              \
        "--train", NULL, BC_OPT_IN, offsetof(T, field), 0, 0, 0, BC_OPT_REQUIRED, NULL, "FILE",    \
            "train file (brakecurve-train/1, docs/train-file.md)"                                  \
    }
#define BC_OPT_ROW_V0(T, field)                                                                    \
    {                                                                                              \
        "--v0-kmh", NULL, BC_OPT_NUM, offsetof(T, field), 0, 1e-3, 500.0, BC_OPT_REQUIRED, NULL,   \
            "V", "speed at the brake command, 0 < V <= 500 km/h"                                   \
    }
#define BC_OPT_ROW_BRAKE(T, field, help)                                                           \
    {                                                                                              \
        "--brake", NULL, BC_OPT_BRAKE, offsetof(T, field), 0, 0, 0, BC_OPT_REQUIRED, NULL, "MODE", \
            help                                                                                   \
    }
/* DDS: the train id (1..31 characters) and the domain (0..230). */
#define BC_OPT_ROW_TRAIN_ID(T, field, flags, help)                                                 \
    {                                                                                              \
        "--train-id", NULL, BC_OPT_STR, offsetof(T, field), 0, 1, BC_DDS_TRAIN_ID_SIZE - 1, flags, \
            NULL, "ID", help                                                                       \
    }
#define BC_OPT_ROW_DOMAIN(T, field, flags, help)                                                   \
    {                                                                                              \
        "--domain", NULL, BC_OPT_INT, offsetof(T, field), 0, 0, BC_DDS_DOMAIN_MAX, flags, NULL,    \
            "N", help                                                                              \
    }
/* --rate X (old spelling --speed): X times real time. */
#define BC_OPT_ROW_RATE(T, field, help)                                                            \
    {                                                                                              \
        "--rate", "--speed", BC_OPT_NUM, offsetof(T, field), 0, 0.01, 1000.0, 0, NULL, "X", help   \
    }
/* --security DIR: a DDS Security identity bundle (docs/security.md). */
#define BC_OPT_ROW_SECURITY(T, field, help)                                                        \
    {                                                                                              \
        "--security", NULL, BC_OPT_STR, offsetof(T, field), 0, 0, 0, 0, NULL, "DIR", help          \
    }
#define BC_OPT_ROW_QUIET(T, field)                                                                 \
    {                                                                                              \
        "--quiet", NULL, BC_OPT_FLAG, offsetof(T, field), 0, 0, 0, 0, NULL, NULL,                  \
            "no progress on stderr (shown only when it is a terminal)"                             \
    }

#define BC_ARGS_MAX_OPTS 64
/* bc_args_parse: go on with the command. Any other value is the exit code. */
#define BC_ARGS_CONTINUE (-1)

/* Read argv[1..argc-1] against spec into args (already holding the
 * defaults). --help / -h anywhere prints the help and gives BC_EXIT_OK; a
 * usage error gives BC_EXIT_USAGE after one line on stderr; an output path
 * that cannot be written (bc_out_check) gives BC_EXIT_FAILURE. Otherwise
 * BC_ARGS_CONTINUE. */
int bc_args_parse(const bc_cmd_spec *spec, int argc, char **argv, void *args);

/* The help text: usage, about, "required:"/"options:" from the table, tail. */
void bc_args_help(const bc_cmd_spec *spec, FILE *out);

/* 1 when option NAME (canonical spelling) of spec is set in given. */
int bc_args_given(const bc_cmd_spec *spec, unsigned long long given, const char *name);

/* --- outputs ---------------------------------------------------------------
 * '-' is standard output wherever a file is written. A file is written to a
 * temporary name beside it and renamed over it when complete, so that a
 * failed run leaves what was there before; a path that is not a regular
 * file (a device such as /dev/full, a FIFO, a symbolic link) is written in
 * place and never removed: a tool removes only what it created. */
typedef struct bc_out {
    FILE *f;
    const char *path; /* as given */
    char tmp[4096];   /* the temporary file, "" when writing in place */
    int to_stdout;
} bc_out;

/* Before the work: '-', or a path that is not a directory, in an existing
 * directory, writable. 0, or -1 after "bcurve CMD: OPTION: cannot write
 * 'PATH': reason". */
int bc_out_check(const char *cmd, const char *option, const char *path);

/* The same for a directory the command creates if missing. */
int bc_out_check_dir(const char *cmd, const char *option, const char *path);

/* Open path for writing ('-': stdout). 0, or -1 after a one-line error. */
int bc_out_open(bc_out *o, const char *cmd, const char *option, const char *path);

/* Flush, check for write errors, close and put the file in place. 0, or -1
 * after "bcurve CMD: OPTION: error writing 'PATH': reason" (the temporary
 * file removed). */
int bc_out_close(bc_out *o, const char *cmd, const char *option);

/* Give up: close, remove the temporary file (never o->path itself). */
void bc_out_abort(bc_out *o);

/* At the end of a command that printed to stdout: flush it and check for
 * errors (a full disk, a closed pipe). 0, or -1 after "bcurve CMD: standard
 * output: write error: reason". */
int bc_stdout_finish(const char *cmd);

/* --- progress --------------------------------------------------------------
 * Long jobs report progress on stderr when it is a terminal (one line,
 * rewritten about once a second), unless --quiet; with log_lines also when
 * it is not (a line every 10 s and one at the end, for batch logs: sweep).
 * The library calls the callback, it never prints. */
typedef struct bc_progress {
    const char *cmd, *unit; /* "rides", "stops" */
    int tty;                /* stderr is a terminal */
    int enabled;            /* lines are written */
    int shown;              /* an unfinished terminal line is shown */
    double start_s, last_s; /* CLOCK_MONOTONIC */
} bc_progress;

void bc_progress_init(bc_progress *p, const char *cmd, const char *unit, int quiet, int log_lines);
/* A callback for the library: ctx is a bc_progress. */
void bc_progress_cb(void *ctx, long long done, long long total);
/* End the progress line (before other stderr output or at the end). */
void bc_progress_end(bc_progress *p);

/* For a loop over argv: if argv[*i] is OPTION, store its value (the next
 * argument, or the part after '=' in "--opt=value") in *ret_value, advance *i
 * and return 1. Returns 0 if argv[*i] is another option, -1 (after printing
 * "OPTION needs a value") when the value is missing. */
int bc_args_match(const char *cmd, int argc, char **argv, int *i, const char *option,
                  const char **ret_value);

/* 1 if arg asks for a command's help (--help or -h). */
int bc_args_is_help(const char *arg);

/* A whole number lo <= value <= hi; prints "OPTION: 'TEXT' is not a whole
 * number" (or the range) and returns -1 on failure. */
int bc_args_whole_in(const char *cmd, const char *option, const char *text, double lo, double hi,
                     long *ret);

/* A generator seed: a decimal whole number 0..2^63-1 without sign; -1
 * after "OPTION: 'TEXT' is not a whole number 0..2^63-1". */
int bc_args_seed(const char *cmd, const char *option, const char *text, unsigned long long *ret);

/* "emergency" or "service" for OPTION; -1 after a one-line error. */
int bc_args_brake_mode(const char *cmd, const char *option, const char *text, int *ret_mode);

/* Append a "KEY=VALUE" override given to OPTION to sets[*n] (at most max);
 * -1 after a one-line error (no '=', empty key, too many). */
int bc_args_set(const char *cmd, const char *option, const char *text, const char **sets, size_t *n,
                size_t max);

/* Install handler for SIGINT and SIGTERM (a monitor's "stop" request). */
void bc_args_on_stop_signals(void (*handler)(int));

/* Write s as SVG/XML text (&, <, >, " escaped). */
void bc_args_xml_text(FILE *out, const char *s);

struct bc_dds_config;

/* `--security DIR` of a DDS command: load the identity bundle DIR
 * (lib/ddsio/dds_security.h) into the process's one bundle and set
 * cfg->security; NULL dir: nothing. -1 after a one-line error naming the
 * document and the file. */
int bc_args_dds_security(const char *cmd, const char *dir, struct bc_dds_config *cfg);

/* Subcommands: return the process exit code. argv[0] is the subcommand name. */
int bc_cmd_stop(int argc, char **argv);
int bc_cmd_formula(int argc, char **argv);
int bc_cmd_curves(int argc, char **argv);
int bc_cmd_watch(int argc, char **argv);
int bc_cmd_display(int argc, char **argv);
int bc_cmd_feed(int argc, char **argv);
int bc_cmd_montecarlo(int argc, char **argv);
int bc_cmd_sweep(int argc, char **argv);
int bc_cmd_diagnose(int argc, char **argv);
int bc_cmd_synth(int argc, char **argv);

#endif
