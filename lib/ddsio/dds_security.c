/* DDS Security documents and plugin properties (docs/security.md). */
#include "ddsio/dds_security.h"
#include "ddsio/dds.h"

#include <errno.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#ifndef BC_DDS_SECURITY_PLUGIN_DIR
#define BC_DDS_SECURITY_PLUGIN_DIR ""
#endif

/* Larger than any certificate or document this project makes (a few kB). */
#define MAX_DOCUMENT_BYTES (1024L * 1024L)

static const char *const keys[BC_DDS_SEC_DOCUMENTS] = {"identity_ca", "identity_certificate",
                                                       "private_key", "permissions_ca",
                                                       "governance",  "permissions"};
static const char *const bundle_names[BC_DDS_SEC_DOCUMENTS] = {
    "identity_ca.pem",    "cert.pem",       "key.pem",
    "permissions_ca.pem", "governance.p7s", "permissions.p7s"};
/* The Cyclone DDS property of each document (DDS Security 1.1, 9.3.1 and
 * 9.4.1, as Cyclone's plugins name them). */
static const char *const props[BC_DDS_SEC_DOCUMENTS] = {
    "dds.sec.auth.identity_ca",  "dds.sec.auth.identity_certificate",
    "dds.sec.auth.private_key",  "dds.sec.access.permissions_ca",
    "dds.sec.access.governance", "dds.sec.access.permissions"};

/* The three builtin plugins: property prefix, library, entry points. */
typedef struct plugin {
    const char *prefix, *library, *init, *finalize;
} plugin;
static const plugin plugins[] = {
    {"dds.sec.auth.", "libdds_security_auth.so", "init_authentication", "finalize_authentication"},
    {"dds.sec.access.", "libdds_security_ac.so", "init_access_control", "finalize_access_control"},
    {"dds.sec.crypto.", "libdds_security_crypto.so", "init_crypto", "finalize_crypto"},
};
#define N_PLUGINS (sizeof plugins / sizeof plugins[0])

static bool doc_ok(bc_dds_sec_document d)
{
    return (int)d >= 0 && d < BC_DDS_SEC_DOCUMENTS;
}

const char *bc_dds_security_key(bc_dds_sec_document d)
{
    return doc_ok(d) ? keys[d] : "?";
}

const char *bc_dds_security_bundle_name(bc_dds_sec_document d)
{
    return doc_ok(d) ? bundle_names[d] : "?";
}

const char *bc_dds_security_default_plugin_dir(void)
{
    return BC_DDS_SECURITY_PLUGIN_DIR;
}

static int fail(char *err, size_t errlen, int code, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static int fail(char *err, size_t errlen, int code, const char *fmt, ...)
{
    if (err && errlen > 0) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err, errlen, fmt, ap);
        va_end(ap);
    }
    return code;
}

int bc_dds_security_from_dir(const char *dir, bc_dds_security *ret, char *err, size_t errlen)
{
    if (dir == NULL || dir[0] == '\0' || ret == NULL)
        return fail(err, errlen, -EINVAL, "dds.security: no bundle folder given");
    bc_dds_security s;
    memset(&s, 0, sizeof s);
    for (int i = 0; i < BC_DDS_SEC_DOCUMENTS; i++) {
        int w = snprintf(s.path[i], sizeof s.path[i], "%s/%s", dir, bundle_names[i]);
        if (w < 0 || (size_t)w >= sizeof s.path[i])
            return fail(err, errlen, -ENAMETOOLONG, "dds.security: %s: path too long", dir);
    }
    *ret = s;
    return 0;
}

static const char *plugin_dir(const bc_dds_security *s)
{
    return s->plugin_dir[0] ? s->plugin_dir : BC_DDS_SECURITY_PLUGIN_DIR;
}

/* What document d must contain to be of its kind: NULL if it is. */
static const char *kind_problem(bc_dds_sec_document d, const char *text)
{
    switch (d) {
    case BC_DDS_SEC_IDENTITY_CA:
    case BC_DDS_SEC_IDENTITY_CERT:
    case BC_DDS_SEC_PERMISSIONS_CA:
        return strstr(text, "-----BEGIN CERTIFICATE-----") ? NULL
                                                           : "not a PEM certificate "
                                                             "(no BEGIN CERTIFICATE)";
    case BC_DDS_SEC_PRIVATE_KEY:
        if (strstr(text, "ENCRYPTED PRIVATE KEY-----"))
            return "an encrypted private key (brakecurve gives the plugins no password)";
        return strstr(text, "-----BEGIN ") && strstr(text, "PRIVATE KEY-----")
                   ? NULL
                   : "not a PEM private key (no BEGIN ... PRIVATE KEY)";
    case BC_DDS_SEC_GOVERNANCE:
    case BC_DDS_SEC_PERMISSIONS:
        if (!strstr(text, "MIME-Version:") || !strstr(text, "pkcs7-signature"))
            return "not an S/MIME signed document (sign it with the permissions CA: "
                   "openssl smime -sign, docs/security.md)";
        if (d == BC_DDS_SEC_GOVERNANCE && !strstr(text, "<domain_access_rules"))
            return "signed, but not a governance document (no <domain_access_rules>)";
        if (d == BC_DDS_SEC_PERMISSIONS && !strstr(text, "<permissions"))
            return "signed, but not a permissions document (no <permissions>)";
        return NULL;
    default:
        return "unknown document";
    }
}

static int check_document(const bc_dds_security *s, bc_dds_sec_document d, char *err, size_t errlen)
{
    const char *path = s->path[d];
    if (path[0] == '\0')
        return fail(err, errlen, -EINVAL, "dds.security.%s: no file given", keys[d]);
    struct stat st;
    if (stat(path, &st) < 0)
        return fail(err, errlen, -errno, "dds.security.%s: %s: %s", keys[d], path, strerror(errno));
    if (S_ISDIR(st.st_mode))
        return fail(err, errlen, -EISDIR, "dds.security.%s: %s: is a folder, expected a file",
                    keys[d], path);
    if (st.st_size == 0 || st.st_size > MAX_DOCUMENT_BYTES)
        return fail(err, errlen, st.st_size == 0 ? -EINVAL : -EFBIG,
                    "dds.security.%s: %s: %lld bytes, expected 1 byte to 1 MiB", keys[d], path,
                    (long long)st.st_size);
    FILE *f = fopen(path, "rb");
    if (!f)
        return fail(err, errlen, -errno, "dds.security.%s: %s: %s", keys[d], path, strerror(errno));
    char *text = malloc((size_t)st.st_size + 1);
    size_t n = text ? fread(text, 1, (size_t)st.st_size, f) : 0;
    bool read_error = ferror(f) != 0;
    fclose(f);
    if (!text)
        return fail(err, errlen, -ENOMEM, "dds.security.%s: out of memory", keys[d]);
    if (read_error) {
        free(text);
        return fail(err, errlen, -EIO, "dds.security.%s: %s: read error", keys[d], path);
    }
    text[n] = '\0';
    /* a NUL inside is not text: strstr stops at it and finds nothing */
    const char *problem = kind_problem(d, text);
    free(text);
    if (problem)
        return fail(err, errlen, -EINVAL, "dds.security.%s: %s: %s", keys[d], path, problem);
    return 0;
}

int bc_dds_security_check(const bc_dds_security *s, char *err, size_t errlen)
{
    if (s == NULL)
        return fail(err, errlen, -EINVAL, "dds.security: no documents");
    for (int i = 0; i < BC_DDS_SEC_DOCUMENTS; i++) {
        int rc = check_document(s, (bc_dds_sec_document)i, err, errlen);
        if (rc < 0)
            return rc;
    }
    const char *dir = plugin_dir(s);
    if (dir[0] == '\0')
        return 0;
    for (size_t i = 0; i < N_PLUGINS; i++) {
        char lib[BC_DDS_SECURITY_PATH_MAX + 64];
        snprintf(lib, sizeof lib, "%s/%s", dir, plugins[i].library);
        if (access(lib, R_OK) < 0)
            return fail(err, errlen, -errno,
                        "dds.security.plugin_dir: %s: %s (Cyclone DDS's security plugins)", lib,
                        strerror(errno));
    }
    return 0;
}

int bc_dds_security_load_dir(const char *dir, bc_dds_security *ret, char *err, size_t errlen)
{
    bc_dds_security s;
    int rc = bc_dds_security_from_dir(dir, &s, err, errlen);
    if (rc == 0)
        rc = bc_dds_security_check(&s, err, errlen);
    if (rc == 0)
        *ret = s;
    return rc;
}

int bc_dds_config_secure(struct bc_dds_config *cfg, const char *dir, bc_dds_security *storage,
                         char *err, size_t errlen)
{
    if (cfg == NULL || storage == NULL)
        return fail(err, errlen, -EINVAL, "dds.security: invalid arguments");
    int rc = bc_dds_security_load_dir(dir, storage, err, errlen);
    if (rc == 0)
        cfg->security = storage;
    return rc;
}

int bc_dds_security_qos(const bc_dds_security *s, dds_qos_t *qos)
{
    if (s == NULL || qos == NULL)
        return -EINVAL;
    char buf[BC_DDS_SECURITY_PATH_MAX + 64], name[64];
    const char *dir = plugin_dir(s);
    for (size_t i = 0; i < N_PLUGINS; i++) {
        const plugin *p = &plugins[i];
        int w = dir[0] ? snprintf(buf, sizeof buf, "%s/%s", dir, p->library)
                       : snprintf(buf, sizeof buf, "%s", p->library);
        if (w < 0 || (size_t)w >= sizeof buf)
            return -ENAMETOOLONG;
        snprintf(name, sizeof name, "%slibrary.path", p->prefix);
        dds_qset_prop(qos, name, buf);
        snprintf(name, sizeof name, "%slibrary.init", p->prefix);
        dds_qset_prop(qos, name, p->init);
        snprintf(name, sizeof name, "%slibrary.finalize", p->prefix);
        dds_qset_prop(qos, name, p->finalize);
    }
    for (int i = 0; i < BC_DDS_SEC_DOCUMENTS; i++) {
        int w = snprintf(buf, sizeof buf, "file:%s", s->path[i]);
        if (w < 0 || (size_t)w >= sizeof buf)
            return -ENAMETOOLONG;
        dds_qset_prop(qos, props[i], buf);
    }
    return 0;
}
