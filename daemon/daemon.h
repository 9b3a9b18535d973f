/* brakecurved's wiring (docs/daemon.md): the state of one daemon process,
 * shared by main.c (start-up), inputs.c (decoding CAN frames), dds_inputs.c
 * (decoding DDS samples), loop.c (the fixed-step loop) and record.c (the
 * JSON-lines record). The decisions are the library's: the input latch
 * (lib/etcs/latch.c) judges every input, lib/etcs/onboard.c the cycle. */
#ifndef BC_DAEMON_DAEMON_H
#define BC_DAEMON_DAEMON_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "etcs/latch.h"
#include "etcs/onboard.h"
#include "io/bcframes.h"
#include "io/daemon_config.h"
#include "io/dbc.h"
#include "platform/canport.h"
#include "platform/clock.h"
#include "physics/units.h"

/* Where the braking model comes from (the IDL's ModelSource). */
typedef enum { BC_MODEL_LAMBDA = 0, BC_MODEL_GAMMA, BC_MODEL_PHYSICS } bc_model_source;

/* The braking models TrainData may select (daemon/train_data.c,
 * docs/daemon.md "Train data"), prepared at start-up so that applying one
 * is a fixed-size copy: the configured train (the scenario's, or its
 * physics-derived gamma model), the lambda factors (Kv_int, Kr_int,
 * Kt_int) a lambda train uses, and the consist summary of the train file
 * the physics model was derived from. */
typedef struct bc_train_models {
    bc_etcs_train configured;
    bc_model_source configured_source;
    bc_lambda_train lambda_base;
    char file_name[64]; /* base name of the train file, "" without one */
    int file_vehicles;
    double file_mass_kg, file_length_m;
    double model_v_max_mps; /* speeds the configured model covers */
    bool have_version;      /* a TrainData sample has been applied */
    uint32_t version;       /* its version */
} bc_train_models;

/* Cycle-time statistics over a window (Health). */
#define BC_STATS_WINDOW 1024

typedef struct bc_cycle_stats {
    uint32_t n;
    uint32_t us[BC_STATS_WINDOW];
    uint64_t overruns;         /* cycles that ended after the next cycle's deadline */
    uint64_t missed_deadlines; /* deadlines skipped because of them */
    uint32_t max_us_run;       /* longest cycle since start */
} bc_cycle_stats;

/* The window's cycle times sorted once (Health, the exit summary). */
typedef struct bc_cycle_summary {
    uint32_t n, min_us, median_us, p99_us, max_us;
} bc_cycle_summary;

/* Restart on the safe side (daemon/restart.c, docs/daemon.md "Restart").
 * What the state file said at start-up. */
typedef enum {
    BC_STATE_NONE = 0, /* no state file configured */
    BC_STATE_RESTORED, /* read and valid */
    BC_STATE_MISSING,  /* configured, not there: first start, or removed */
    BC_STATE_CORRUPT   /* there but unreadable or inconsistent */
} bc_state_origin;

/* The state kept across restarts (written atomically when it changes). */
typedef struct bc_persist {
    bool trip;        /* a train trip is latched */
    bool eb;          /* the emergency brake is commanded */
    bool ma_from_dds; /* the MA in use came from DDS (not the configuration) */
} bc_persist;

typedef struct bc_restart {
    bc_state_origin origin;
    char path[1024];             /* "" without a state file */
    char why[160];               /* what was wrong with a corrupt file */
    bc_persist restored;         /* as read (all false unless RESTORED) */
    bool need_standstill;        /* the start-up safe state waits for standstill */
    bool need_dds_ma;            /* ... for a DDS MA (the configuration's is not taken) */
    bool acknowledge_trip;       /* --acknowledge-trip: the restored trip, at standstill */
    bool active;                 /* start-up safe state: EB until both are met */
    bool released;               /* it ended in this run */
    uint64_t released_cycle;     /* the cycle it ended in */
    int64_t standstill_since_ns; /* INT64_MIN: not at standstill */
    uint64_t ma_accepted_at_start;
    bc_persist last; /* last handed to the writer */
} bc_restart;

typedef struct bc_daemon {
    bc_daemon_config cfg;
    bool replay, as_fast_as_possible;
    uint64_t max_cycles; /* 0: until the input ends (replay) or a signal */
    struct bc_clock clock;
    struct bc_canport can;
    /* A replayed log is paced by its own simulated clock, set to the cycle's
     * deadline every cycle, so that the frames a cycle latches are the same
     * in real time and as fast as possible. log_offset_ns maps its times
     * onto the loop clock. */
    struct bc_clock log_clock;
    int64_t log_offset_ns;
    bool can_open;
    bool can_ended;       /* the log port delivered its last frame */
    const char *log_name; /* the replayed log, NULL live */
    bc_dbc *dbc;
    bc_bcframes frames;
    bc_onboard *ob;
    bc_latch latch; /* every input's validation, ageing and counting */
    bc_cycle_stats cycle_stats;
    FILE *record;
    uint32_t curves_version;
    bc_train_models models;
    bc_model_source model_source; /* of the train in use */
    double confidence_level_pct;  /* of its model (BrakingCurves) */
    uint64_t watchdog_usec;       /* 0: no watchdog */
    void *dds;                    /* bc_dds*, NULL without DDS (daemon/publish.c) */
    /* loop clock + epoch_offset_ns = UNIX epoch time (live) or the replayed
     * log's time (replay), as the IDL's _time_ns fields say */
    int64_t epoch_offset_ns;
    bool epoch_known;
    char train_id_json[6 * BC_TRAIN_ID_MAX + 1]; /* train_id escaped for JSON */
    bc_restart rs;
    bc_onboard_output last_out; /* of the last cycle (exit summary) */
    bool fatal;                 /* the loop stopped on an input error (exit 1) */
    char stop_why[64];          /* why the loop ended (exit summary) */
} bc_daemon;

/* loop clock time as the train's common time base (see epoch_offset_ns) */
static inline int64_t bc_daemon_epoch_ns(const bc_daemon *d, int64_t now_ns)
{
    return now_ns + d->epoch_offset_ns;
}

/* inputs.c: take every CAN frame that has arrived by now, decode it with
 * the DBC and hand it to the latch with its counter, CRC verdict and
 * receive time. */
void bc_daemon_poll_can(bc_daemon *d);

/* dds_inputs.c: with inputs.dds, take the newest SpeedPosition, BrakePipe,
 * TrainData and MovementAuthority samples, decode them for the latch
 * (received at now_ns, with their source time, counter and the samples
 * superseded) and count the reader statuses (no-op without DDS). */
void bc_daemon_poll_dds(bc_daemon *d, int64_t now_ns);

/* train_data.c: the configured train and the lambda factors as the models
 * TrainData may select (start-up; the train file's summary, if any, is
 * filled in by the caller). */
void bc_daemon_models_init(bc_daemon *d, const bc_etcs_train *scenario_train,
                           const bc_etcs_train *configured);

/* train_data.c: a TrainData sample checked by the latch and, if the model
 * it asks for can be supplied, switch the onboard train from the next
 * cycle on; a rejected one is counted by reason, named on stderr and the
 * train kept. */
void bc_daemon_apply_train_data(bc_daemon *d, const bc_input_meta *m, const bc_input_train_data *t,
                                const void *sample);

/* inputs.c: the latched front the cycle supervises and its confidence
 * interval (estimated, min safe = est - under, max safe = est + over) [m];
 * NaN without a position. */
void bc_daemon_front(const bc_daemon *d, double *ret_est_m, double *ret_min_m, double *ret_max_m);

/* record.c: one JSON line per published sample. */
void bc_record_limits(FILE *f, const bc_daemon *d, int64_t now_ns, const bc_onboard_output *o);
void bc_record_curves(FILE *f, const bc_daemon *d, int64_t now_ns);
void bc_record_health(FILE *f, const bc_daemon *d, int64_t now_ns);
void bc_record_track(FILE *f, const bc_daemon *d, int64_t now_ns);

/* loop.c: run until the end of the input, max_cycles or a stop signal.
 * Returns the process exit code. */
int bc_daemon_run(bc_daemon *d);

/* loop.c: the cycle-time window sorted (static scratch: loop thread only). */
void bc_cycle_stats_summarize(const bc_cycle_stats *s, bc_cycle_summary *ret);

/* record.c: s escaped as the inside of a JSON string into out (n >= 6 *
 * strlen(s) + 1 always fits). */
void bc_json_escape(const char *s, char *out, size_t n);
void bc_record_start(FILE *f, const bc_daemon *d, int64_t now_ns);

/* restart.c: read the state file and decide the start-up safe state
 * (start-up, allocates); name what was found on stderr. Returns 0, or -1
 * when the state file cannot be used at all (a write test failed). */
int bc_restart_init(bc_daemon *d, const char *state_path, bool standstill_required,
                    bool acknowledge_trip);
/* restart.c: the onboard inputs' acknowledgement of a restored trip. */
void bc_restart_inputs(bc_daemon *d, bc_onboard_inputs *in);
/* restart.c: apply the start-up safe state to this cycle's output and
 * hand a changed persistent state to the writer thread (no allocation,
 * no I/O in the loop thread). */
void bc_restart_cycle(bc_daemon *d, int64_t now_ns, const bc_onboard_inputs *in,
                      bc_onboard_output *out);
/* restart.c: write the final state and stop the writer thread. Returns 0
 * or -1 (named on stderr). */
int bc_restart_close(bc_daemon *d);
const char *bc_state_origin_name(bc_state_origin o);

/* publish.c: DDS (no-op when d->dds is NULL). */
int bc_publish_open(bc_daemon *d, char *err, size_t errlen);
void bc_publish_close(bc_daemon *d);
/* Samples the publication ring dropped because the writer thread was
 * behind (real-time runs only), and dds_write calls that failed. */
unsigned long bc_publish_dropped(void);
unsigned long bc_publish_failed(void);
void bc_publish_cycle(bc_daemon *d, int64_t now_ns, const bc_onboard_output *o);

#endif
