/* Daemon configuration reader (lib/io/daemon_config.c, docs/daemon.md):
 * defaults, relative paths, and errors that name the file and the field. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "bc_assert.h"

#include <errno.h>
#include <string.h>

#include "io/daemon_config.h"

static int parse(const char *text, bc_daemon_config *c, char *err)
{
    return bc_daemon_config_parse(text, strlen(text), "demo.conf", "/etc/brakecurve", c, err, 512);
}

static void minimal_file_takes_the_documented_defaults(void **state)
{
    (void)state;
    bc_daemon_config c;
    char err[512];
    assert_int_equal(parse("{\"format\": \"brakecurve-daemon/1\", \"train_id\": \"t1\","
                           " \"scenario\": \"s.json\"}",
                           &c, err),
                     0);
    assert_string_equal(c.train_id, "t1");
    assert_int_equal(c.cycle_ms, 100);
    assert_string_equal(c.scenario_path, "/etc/brakecurve/s.json");
    assert_string_equal(c.train_file_path, "");
    assert_near(c.max_input_age_s, 0.5, 1e-12);
    /* the input latch's defaults (docs/daemon.md) */
    assert_near(c.max_clock_diff_s, 0.2, 1e-12);
    assert_int_equal(c.sequence_window, 3);
    assert_int_equal(c.dds_sequence_window, 16);
    assert_int_equal(c.resync_frames, 3);
    assert_near(c.odometry_tolerance_m, 5.0, 0.0);
    assert_near(c.odometry_max_accel_mps2, 5.0, 0.0);
    assert_int_equal(c.can_port, BC_CAN_NONE);
    assert_true(c.dds_enabled);
    assert_int_equal(c.dds_domain, 0);
    assert_true(c.mlock);
    assert_int_equal(c.rt_priority, 0);
    assert_string_equal(c.state_path, "");
    assert_true(c.standstill_required);
}

static void full_file_is_read_with_paths_resolved(void **state)
{
    (void)state;
    bc_daemon_config c;
    char err[512];
    assert_int_equal(parse("{\"format\": \"brakecurve-daemon/1\", \"train_id\": \"demo\","
                           " \"cycle_ms\": 50, \"scenario\": \"/abs/s.json\","
                           " \"train\": {\"file\": \"t.json\", \"confidence_level_pct\": 99.9},"
                           " \"inputs\": {\"max_age_ms\": 300, \"max_clock_diff_ms\": 50,"
                           " \"sequence_window\": 2, \"dds_sequence_window\": 40,"
                           " \"resync_frames\": 5,"
                           " \"odometry\": {\"tolerance_m\": 8, \"max_accel_mps2\": 3.5},"
                           " \"can\": {\"port\": \"candump\","
                           " \"log\": \"demo.candump\", \"dbc\": \"../can/brakecurve.dbc\"}},"
                           " \"dds\": {\"enabled\": false, \"domain\": 7},"
                           " \"realtime\": {\"mlock\": false, \"priority\": 40},"
                           " \"restart\": {\"state_file\": \"st/demo.state\","
                           " \"standstill_required\": false}}",
                           &c, err),
                     0);
    assert_string_equal(c.state_path, "/etc/brakecurve/st/demo.state");
    assert_false(c.standstill_required);
    assert_int_equal(c.cycle_ms, 50);
    assert_string_equal(c.scenario_path, "/abs/s.json");
    assert_string_equal(c.train_file_path, "/etc/brakecurve/t.json");
    assert_near(c.confidence_level_pct, 99.9, 1e-12);
    assert_near(c.max_input_age_s, 0.3, 1e-12);
    assert_near(c.max_clock_diff_s, 0.05, 1e-12);
    assert_int_equal(c.sequence_window, 2);
    assert_int_equal(c.dds_sequence_window, 40);
    assert_int_equal(c.resync_frames, 5);
    assert_near(c.odometry_tolerance_m, 8.0, 0.0);
    assert_near(c.odometry_max_accel_mps2, 3.5, 0.0);
    assert_int_equal(c.can_port, BC_CAN_CANDUMP);
    assert_string_equal(c.can_log_path, "/etc/brakecurve/demo.candump");
    assert_string_equal(c.dbc_path, "/etc/brakecurve/../can/brakecurve.dbc");
    assert_false(c.dds_enabled);
    assert_int_equal(c.dds_domain, 7);
    assert_false(c.mlock);
    assert_int_equal(c.rt_priority, 40);
}

static void security_bundle_folder_gives_every_document_unless_named(void **state)
{
    (void)state;
    bc_daemon_config c;
    char err[512];
    assert_int_equal(parse("{\"format\": \"brakecurve-daemon/1\", \"train_id\": \"t\","
                           " \"scenario\": \"s\", \"dds\": {\"security\": {\"dir\": \"pki/daemon\","
                           " \"governance\": \"/etc/gov.p7s\"}}}",
                           &c, err),
                     0);
    const bc_daemon_dds_security *s = &c.dds_security;
    assert_true(s->enabled);
    assert_string_equal(s->identity_ca, "/etc/brakecurve/pki/daemon/identity_ca.pem");
    assert_string_equal(s->identity_certificate, "/etc/brakecurve/pki/daemon/cert.pem");
    assert_string_equal(s->private_key, "/etc/brakecurve/pki/daemon/key.pem");
    assert_string_equal(s->permissions_ca, "/etc/brakecurve/pki/daemon/permissions_ca.pem");
    assert_string_equal(s->governance, "/etc/gov.p7s");
    assert_string_equal(s->permissions, "/etc/brakecurve/pki/daemon/permissions.p7s");
    assert_string_equal(s->plugin_dir, "");
    /* no dds.security: no security */
    assert_int_equal(parse("{\"format\": \"brakecurve-daemon/1\", \"train_id\": \"t\","
                           " \"scenario\": \"s\"}",
                           &c, err),
                     0);
    assert_false(c.dds_security.enabled);
}

typedef struct bad_case {
    const char *text;
    const char *path; /* must appear in the message */
} bad_case;

static void errors_name_file_and_field(void **state)
{
    (void)state;
    const bad_case cases[] = {
        {"{\"format\": \"brakecurve-daemon/2\", \"train_id\": \"t\", \"scenario\": \"s\"}",
         "format"},
        {"{\"format\": \"brakecurve-daemon/1\", \"scenario\": \"s\"}", "train_id"},
        {"{\"format\": \"brakecurve-daemon/1\", \"train_id\": \"t\", \"scenario\": \"s\","
         " \"cycle_ms\": 5}",
         "cycle_ms"},
        {"{\"format\": \"brakecurve-daemon/1\", \"train_id\": \"t\", \"scenario\": \"s\","
         " \"colour\": 1}",
         "colour"},
        {"{\"format\": \"brakecurve-daemon/1\", \"train_id\": \"t\", \"scenario\": \"s\","
         " \"inputs\": {\"can\": {\"port\": \"candump\", \"dbc\": \"x.dbc\"}}}",
         "inputs.can.log"},
        {"{\"format\": \"brakecurve-daemon/1\", \"train_id\": \"t\", \"scenario\": \"s\","
         " \"inputs\": {\"can\": {\"port\": \"serial\"}}}",
         "inputs.can.port"},
        {"{\"format\": \"brakecurve-daemon/1\", \"train_id\": \"t\", \"scenario\": \"s\","
         " \"realtime\": {\"priority\": 120}}",
         "realtime.priority"},
        {"{\"format\": \"brakecurve-daemon/1\", \"train_id\": \"t\", \"scenario\": \"s\","
         " \"dds\": {\"domain\": -1}}",
         "dds.domain"},
        /* Cyclone DDS 0.10 refuses 231 and 232 (the port mapping overflows) */
        {"{\"format\": \"brakecurve-daemon/1\", \"train_id\": \"t\", \"scenario\": \"s\","
         " \"dds\": {\"domain\": 231}}",
         "dds.domain"},
        {"{\"format\": \"brakecurve-daemon/1\", \"train_id\": \"t\", \"scenario\": \"s\","
         " \"restart\": {\"standstill_required\": \"no\"}}",
         "restart.standstill_required"},
        {"{\"format\": \"brakecurve-daemon/1\", \"train_id\": \"t\", \"scenario\": \"s\","
         " \"restart\": {\"state\": \"x\"}}",
         "restart.state"},
        /* 10 s of odometry age is no current odometry: at most 1 s */
        {"{\"format\": \"brakecurve-daemon/1\", \"train_id\": \"t\", \"scenario\": \"s\","
         " \"inputs\": {\"max_age_ms\": 10000}}",
         "inputs.max_age_ms"},
        /* a 4-bit counter cannot tell a step of 8 from a step back */
        {"{\"format\": \"brakecurve-daemon/1\", \"train_id\": \"t\", \"scenario\": \"s\","
         " \"inputs\": {\"sequence_window\": 8}}",
         "inputs.sequence_window"},
        {"{\"format\": \"brakecurve-daemon/1\", \"train_id\": \"t\", \"scenario\": \"s\","
         " \"inputs\": {\"resync_frames\": 1}}",
         "inputs.resync_frames"},
        {"{\"format\": \"brakecurve-daemon/1\", \"train_id\": \"t\", \"scenario\": \"s\","
         " \"inputs\": {\"odometry\": {\"max_accel_mps2\": 0.1}}}",
         "inputs.odometry.max_accel_mps2"},
        {"{\"format\": \"brakecurve-daemon/1\", \"train_id\": \"t\", \"scenario\": \"s\","
         " \"inputs\": {\"odometry\": {\"tol\": 1}}}",
         "tol"},
        /* without a bundle folder every document must be named */
        {"{\"format\": \"brakecurve-daemon/1\", \"train_id\": \"t\", \"scenario\": \"s\","
         " \"dds\": {\"security\": {\"identity_ca\": \"a\", \"identity_certificate\": \"b\","
         " \"private_key\": \"c\", \"permissions_ca\": \"d\", \"permissions\": \"f\"}}}",
         "dds.security.governance"},
        {"{\"format\": \"brakecurve-daemon/1\", \"train_id\": \"t\", \"scenario\": \"s\","
         " \"dds\": {\"security\": {\"dir\": \"p\", \"password\": \"x\"}}}",
         "password"},
        {"{\"format\": \"brakecurve-daemon/1\", \"train_id\": \"t\", \"scenario\": \"s\","
         " \"dds\": {\"security\": {\"dir\": \"\"}}}",
         "dds.security.dir"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        bc_daemon_config c;
        char err[512] = "";
        assert_true(parse(cases[i].text, &c, err) < 0);
        if (!strstr(err, "demo.conf") || !strstr(err, cases[i].path))
            fail_msg("case %zu: '%s' lacks the file or '%s'", i, err, cases[i].path);
    }
    char err[512] = "";
    bc_daemon_config c;
    assert_int_equal(bc_daemon_config_read("/nonexistent/x.conf", &c, err, sizeof err), -ENOENT);
    assert_non_null(strstr(err, "/nonexistent/x.conf"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(minimal_file_takes_the_documented_defaults),
        cmocka_unit_test(full_file_is_read_with_paths_resolved),
        cmocka_unit_test(security_bundle_folder_gives_every_document_unless_named),
        cmocka_unit_test(errors_name_file_and_field),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
