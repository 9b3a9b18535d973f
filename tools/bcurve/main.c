/* bcurve: the command-line front of the brakecurve library. */
#include <stdio.h>
#include <string.h>

#include "args.h"

typedef struct subcommand {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} subcommand;

static const subcommand commands[] = {
    {"stop", bc_cmd_stop,
     "simulate one stop of a train and print its distance, time, deceleration"},
    {"formula", bc_cmd_formula, "evaluate an empirical stopping-distance formula"},
    {"curves", bc_cmd_curves, "ETCS braking curves and supervision limits of a scenario"},
    {"watch", bc_cmd_watch, "print the supervision limits and health a daemon publishes (DDS)"},
    {"display", bc_cmd_display, "the live braking-curve display in a browser (DDS or a record)"},
    {"feed", bc_cmd_feed, "turn a measured run into a candump log of the CAN feeds (DBC)"},
    {"montecarlo", bc_cmd_montecarlo, "distribution of the stopping distance over the friction"},
    {"sweep", bc_cmd_sweep, "data set of rides over wagons x friction x traction (sharded)"},
    {"diagnose", bc_cmd_diagnose, "find the physical effect missing between model and runs"},
    {"synth", bc_cmd_synth, "measured-run CSVs from the model with hidden effects and noise"},
};

static void usage(FILE *out)
{
    fprintf(out, "usage: bcurve COMMAND [OPTIONS]\n\n"
                 "brakecurve " BC_VERSION
                 ": braking physics and braking curves for train protection.\n\n"
                 "commands:\n");
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        fprintf(out, "  %-10s %s\n", commands[i].name, commands[i].summary);
    fprintf(out, "\n'bcurve help COMMAND' (or 'bcurve COMMAND --help') documents each command's\n"
                 "options; docs/cli.md has them all, with the rules every command follows.\n"
                 "Exit codes: 0 success, 1 the input data or the computation failed,\n"
                 "2 wrong arguments.\n");
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "bcurve: missing command (try 'bcurve --help')\n");
        return BC_EXIT_USAGE;
    }
    if (strcmp(argv[1], "help") == 0 && argc > 2) { /* bcurve help CMD: CMD --help */
        for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++) {
            if (strcmp(argv[2], commands[i].name) == 0) {
                char *help_argv[] = {argv[2], "--help", NULL};
                return commands[i].run(2, help_argv);
            }
        }
        fprintf(stderr, "bcurve: help: unknown command '%s' (try 'bcurve --help')\n", argv[2]);
        return BC_EXIT_USAGE;
    }
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 ||
        strcmp(argv[1], "help") == 0) {
        usage(stdout);
        return bc_stdout_finish("help") < 0 ? BC_EXIT_FAILURE : BC_EXIT_OK;
    }
    if (strcmp(argv[1], "--version") == 0) {
        printf("bcurve %s\n", BC_VERSION);
        return BC_EXIT_OK;
    }
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++) {
        if (strcmp(argv[1], commands[i].name) == 0)
            return commands[i].run(argc - 1, argv + 1);
    }
    fprintf(stderr, "bcurve: unknown command '%s' (try 'bcurve --help')\n", argv[1]);
    return BC_EXIT_USAGE;
}
