/* Daemon configuration files (`"format": "brakecurve-daemon/1"`, JSON),
 * documented in docs/daemon.md. Paths inside are resolved relative to the
 * configuration file's folder. Every error names the file, the JSON path,
 * the bad value and what was expected. */
#ifndef BC_IO_DAEMON_CONFIG_H
#define BC_IO_DAEMON_CONFIG_H

#include <stdbool.h>
#include <stddef.h>

#define BC_DAEMON_PATH_MAX 1024
#define BC_TRAIN_ID_MAX 32
#define BC_DDS_DOMAIN_MAX 230 /* the highest domain Cyclone DDS 0.10 accepts */

typedef enum { BC_CAN_NONE = 0, BC_CAN_SOCKETCAN, BC_CAN_CANDUMP } bc_can_port_kind;

/* dds.security (docs/security.md): the DDS Security documents of the
 * daemon's identity, each a path ("" in plugin_dir: the build's plugins). */
typedef struct bc_daemon_dds_security {
    bool enabled; /* a dds.security object was given */
    char identity_ca[BC_DAEMON_PATH_MAX];
    char identity_certificate[BC_DAEMON_PATH_MAX];
    char private_key[BC_DAEMON_PATH_MAX];
    char permissions_ca[BC_DAEMON_PATH_MAX];
    char governance[BC_DAEMON_PATH_MAX];
    char permissions[BC_DAEMON_PATH_MAX];
    char plugin_dir[BC_DAEMON_PATH_MAX];
} bc_daemon_dds_security;

typedef struct bc_daemon_config {
    char train_id[BC_TRAIN_ID_MAX];           /* DDS key, 1-31 characters */
    int cycle_ms;                             /* 10-200, default 100 */
    char scenario_path[BC_DAEMON_PATH_MAX];   /* train, national values, initial MA, options */
    char train_file_path[BC_DAEMON_PATH_MAX]; /* "" or a train file: physics-derived gamma model */
    double confidence_level_pct;              /* for the train file's Kdry_rst; NaN: M_NVEBCL */
    double max_input_age_s;                   /* inputs.max_age_ms 20-1000, default 500 ms */
    double max_clock_diff_s;                  /* inputs.max_clock_diff_ms 0-1000, default 200 ms */
    unsigned sequence_window;                 /* inputs.sequence_window 1-7, default 3 */
    unsigned dds_sequence_window;             /* inputs.dds_sequence_window 1-1000, default 16 */
    unsigned resync_frames;                   /* inputs.resync_frames 2-15, default 3 */
    double odometry_tolerance_m;              /* inputs.odometry.tolerance_m 0-100, default 5 m */
    double odometry_max_accel_mps2;           /* inputs.odometry.max_accel_mps2 0.5-20, default 5 */
    bc_can_port_kind can_port;                /* inputs.can.port */
    char can_interface[32];                   /* SocketCAN interface, default "can0" */
    char can_log_path[BC_DAEMON_PATH_MAX];    /* candump log for port "candump" */
    char dbc_path[BC_DAEMON_PATH_MAX];        /* signal database, required with CAN */
    bool dds_enabled;                         /* dds.enabled, default true */
    int dds_domain;                           /* dds.domain 0-230, default 0 */
    bc_daemon_dds_security dds_security;      /* dds.security, default none */
    bool dds_inputs; /* inputs.dds: take SpeedPosition/BrakePipe/MA from DDS */
    bool mlock;      /* realtime.mlock, default true */
    int rt_priority; /* realtime.priority: 0 = no SCHED_FIFO, 1-99 */
    /* restart.state_file: the state kept across restarts ("" = none) */
    char state_path[BC_DAEMON_PATH_MAX];
    /* restart.standstill_required (default true): after a start, EB until
     * standstill and a fresh MA */
    bool standstill_required;
} bc_daemon_config;

/* Read a configuration file. Returns 0 or a negative errno with a one-line
 * message in err; ret untouched on failure. */
int bc_daemon_config_read(const char *path, bc_daemon_config *ret, char *err, size_t errlen);

/* The same from text; `name` stands for the file and `dir` is the folder
 * relative paths are resolved against ("" for the current one). */
int bc_daemon_config_parse(const char *text, size_t len, const char *name, const char *dir,
                           bc_daemon_config *ret, char *err, size_t errlen);

#endif
