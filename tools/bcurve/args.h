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

/* For a loop over argv: if argv[*i] is OPTION, store its value (the next
 * argument, or the part after '=' in "--opt=value") in *ret_value, advance *i
 * and return 1. Returns 0 if argv[*i] is another option, -1 (after printing
 * "OPTION needs a value") when the value is missing. */
int bc_args_match(const char *cmd, int argc, char **argv, int *i, const char *option,
                  const char **ret_value);

/* In a command's option loop: bc_args_match of argv[i] against option, with
 * the loop's CMD, argc, argv, i and val (const char *) in scope. */
#define BC_ARGS_OPT(option) bc_args_match(CMD, argc, argv, &i, (option), &val)

/* 1 if arg asks for a command's help (--help or -h). */
int bc_args_is_help(const char *arg);

/* A whole number lo <= value <= hi; prints "OPTION: 'TEXT' is not a whole
 * number" (or the range) and returns -1 on failure. */
int bc_args_whole_in(const char *cmd, const char *option, const char *text, double lo, double hi,
                     long *ret);

/* "emergency" or "service" for OPTION; -1 after a one-line error. */
int bc_args_brake_mode(const char *cmd, const char *option, const char *text, int *ret_mode);

/* Append a "KEY=VALUE" override given to OPTION to sets[*n] (at most max);
 * -1 after a one-line error (no '=', empty key, too many). */
int bc_args_set(const char *cmd, const char *option, const char *text, const char **sets, size_t *n,
                size_t max);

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
int bc_cmd_feed(int argc, char **argv);
int bc_cmd_montecarlo(int argc, char **argv);
int bc_cmd_sweep(int argc, char **argv);
int bc_cmd_diagnose(int argc, char **argv);
int bc_cmd_synth(int argc, char **argv);

#endif
