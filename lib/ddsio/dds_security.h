/* DDS Security of a brakecurve participant (docs/security.md): the six
 * documents of one identity, checked before Cyclone DDS sees them, and the
 * participant QoS properties that load Cyclone's builtin plugins (PKI-DH
 * authentication, signed governance and permissions access control,
 * AES-GCM cryptography) with them.
 *
 * A process picks an identity (the daemon, a trackside publisher, a sensor
 * gateway, a display) either document by document (the daemon's
 * dds.security keys) or as a bundle folder holding the six files under
 * fixed names (what scripts/make-test-pki makes and `--security DIR` of
 * the tools takes): identity_ca.pem, cert.pem, key.pem, permissions_ca.pem,
 * governance.p7s, permissions.p7s.
 *
 * Errors: negative errno codes with a one-line message naming the document
 * (its key), the file and what is wrong. */
#ifndef BC_DDSIO_DDS_SECURITY_H
#define BC_DDSIO_DDS_SECURITY_H

#include <stddef.h>

#include <dds/dds.h>

#define BC_DDS_SECURITY_PATH_MAX 1024

typedef enum {
    BC_DDS_SEC_IDENTITY_CA = 0, /* identity CA certificate (PEM) */
    BC_DDS_SEC_IDENTITY_CERT,   /* this participant's certificate (PEM) */
    BC_DDS_SEC_PRIVATE_KEY,     /* its private key (PEM, unencrypted) */
    BC_DDS_SEC_PERMISSIONS_CA,  /* permissions CA certificate (PEM) */
    BC_DDS_SEC_GOVERNANCE,      /* governance document signed by the permissions CA (S/MIME) */
    BC_DDS_SEC_PERMISSIONS,     /* this participant's permissions, signed likewise */
    BC_DDS_SEC_DOCUMENTS
} bc_dds_sec_document;

typedef struct bc_dds_security {
    char path[BC_DDS_SEC_DOCUMENTS][BC_DDS_SECURITY_PATH_MAX];
    /* the folder of libdds_security_{auth,ac,crypto}.so; "" = the one
     * found at build time (bc_dds_security_default_plugin_dir) */
    char plugin_dir[BC_DDS_SECURITY_PATH_MAX];
} bc_dds_security;

/* "identity_ca", "identity_certificate", "private_key", "permissions_ca",
 * "governance", "permissions" (the daemon configuration's keys); "?". */
const char *bc_dds_security_key(bc_dds_sec_document d);

/* The file name of document d in a bundle folder ("cert.pem", ...); "?". */
const char *bc_dds_security_bundle_name(bc_dds_sec_document d);

/* The plugin folder the build found ("" if none: the loader's path). */
const char *bc_dds_security_default_plugin_dir(void);

/* Fill *ret with the six documents of bundle folder dir (no plugin dir).
 * Returns 0, -EINVAL (NULL or empty dir), -ENAMETOOLONG. */
int bc_dds_security_from_dir(const char *dir, bc_dds_security *ret, char *err, size_t errlen);

/* Check every document before a participant is made with them: the file
 * exists and is readable, is not empty or huge (1 MiB), and is of its
 * kind: a PEM certificate, a PEM private key, an S/MIME signed document
 * (its signature and content are the plugins' to verify, at
 * bc_dds_open). The plugins must be in the plugin folder. Returns 0,
 * -ENOENT, -EACCES, -EISDIR, -EFBIG, -EINVAL (wrong kind), -EIO; err gets
 * "dds.security.KEY: FILE: what" (err may be NULL). */
int bc_dds_security_check(const bc_dds_security *s, char *err, size_t errlen);

/* bc_dds_security_from_dir then bc_dds_security_check: what a tool's
 * `--security DIR` (bcurve watch, feed, display) does. */
int bc_dds_security_load_dir(const char *dir, bc_dds_security *ret, char *err, size_t errlen);

struct bc_dds_config;

/* For a tool's `--security DIR` (bcurve watch, feed, display, the test
 * publishers): bc_dds_security_load_dir into *storage (which must outlive
 * the bc_dds_open) and cfg->security = storage. Returns 0 or the load's
 * error, with its message in err. */
int bc_dds_config_secure(struct bc_dds_config *cfg, const char *dir, bc_dds_security *storage,
                         char *err, size_t errlen);

/* Set the dds.sec.* properties of s on a participant QoS. Returns 0,
 * -ENAMETOOLONG (a "file:" URI does not fit). */
int bc_dds_security_qos(const bc_dds_security *s, dds_qos_t *qos);

#endif
