/* libFuzzer target for the daemon configuration reader
 * (lib/io/daemon_config.c, docs/daemon.md).
 *
 * Input: the document, read as if it were /etc/brakecurve/fuzz.conf. Seed
 * corpus: tests/data/daemon-config. The reader
 * must never crash, leak or read out of bounds, must leave a one-line
 * message on failure, and a configuration it accepts must hold what
 * docs/daemon.md promises: a train id of 1-31 characters, the cycle and
 * the input age within their ranges, a scenario path, the DDS domain in
 * range, CAN's files when CAN is configured, and all six DDS Security
 * documents when dds.security is given. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "io/daemon_config.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check(const bc_daemon_config *c)
{
    size_t n = strnlen(c->train_id, sizeof c->train_id);
    if (n < 1 || n >= sizeof c->train_id)
        abort();
    if (c->cycle_ms < 10 || c->cycle_ms > 200 || !(c->max_input_age_s >= 0.01) ||
        !(c->max_input_age_s <= 10.0) || c->scenario_path[0] == '\0')
        abort();
    if (c->dds_domain < 0 || c->dds_domain > 232 || c->rt_priority < 0 || c->rt_priority > 99)
        abort();
    if (c->can_port != BC_CAN_NONE && c->dbc_path[0] == '\0')
        abort();
    if (c->can_port == BC_CAN_CANDUMP && c->can_log_path[0] == '\0')
        abort();
    const bc_daemon_dds_security *s = &c->dds_security;
    if (s->enabled && (!s->identity_ca[0] || !s->identity_certificate[0] || !s->private_key[0] ||
                       !s->permissions_ca[0] || !s->governance[0] || !s->permissions[0]))
        abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    bc_daemon_config *c = malloc(sizeof *c);
    char err[512];
    if (!c)
        return 0;
    err[0] = '\0';
    int rc = bc_daemon_config_parse((const char *)data, size, "fuzz.conf", "/etc/brakecurve", c,
                                    err, sizeof err);
    if (rc < 0 && (err[0] == '\0' || strchr(err, '\n')))
        abort();
    if (rc == 0)
        check(c);
    free(c);
    return 0;
}
