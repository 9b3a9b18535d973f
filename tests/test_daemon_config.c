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
                           " \"inputs\": {\"max_age_ms\": 300, \"can\": {\"port\": \"candump\","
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
    assert_int_equal(c.can_port, BC_CAN_CANDUMP);
    assert_string_equal(c.can_log_path, "/etc/brakecurve/demo.candump");
    assert_string_equal(c.dbc_path, "/etc/brakecurve/../can/brakecurve.dbc");
    assert_false(c.dds_enabled);
    assert_int_equal(c.dds_domain, 7);
    assert_false(c.mlock);
    assert_int_equal(c.rt_priority, 40);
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
        cmocka_unit_test(errors_name_file_and_field),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
