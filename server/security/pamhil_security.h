/* pamhil_security.h - DDS Security for a participant from `--security DIR/NAME`
 * (docs/security.md): the files pamhil-keys makes, checked with OpenSSL
 * before Cyclone sees them (Cyclone gives only a bare error code and prints
 * its reason on stderr), and the DDS Security 1.1 participant properties.
 *
 *   DIR/ca.pem                   identity CA: signs the certificates
 *   DIR/permissions-ca.pem       permissions CA: signs governance and permissions
 *                                (a CA of its own: an identity's key chains to
 *                                the identity CA and must not sign permissions)
 *   DIR/governance.p7s           governance, S/MIME signed by the permissions CA
 *   DIR/NAME/cert.pem key.pem    the identity, its certificate signed by the CA
 *   DIR/NAME/permissions.p7s     its permissions, S/MIME signed by the permissions CA
 *   DIR/crl.pem                  optional: the certificates the CA revoked
 *
 * CYCLONEDDS_URI is left as it is: the security settings go into the
 * participant's QoS, not into the XML configuration.
 */
#ifndef PAMHIL_SECURITY_H
#define PAMHIL_SECURITY_H

#include <limits.h>
#include <stddef.h>
#include <time.h>

#include <dds/dds.h>

#define PAMHIL_SECURITY_MSG_MAX 512
/* the highest domain id Cyclone's governance parser accepts (pamhil-keys) */
#define PAMHIL_SECURITY_DOMAIN_MAX 230u

struct pamhil_security {
	char ca[PATH_MAX];
	char permissions_ca[PATH_MAX];
	char cert[PATH_MAX];
	char key[PATH_MAX];
	char governance[PATH_MAX];
	char permissions[PATH_MAX];
	char crl[PATH_MAX]; /* "" when DIR has no crl.pem */
};

/* Resolve DIR/NAME into the absolute paths only, no check (tests). 0, or -1
 * with msg. */
int pamhil_security_resolve(struct pamhil_security *sec, const char *dir_name, char *msg, size_t len);

/* Resolve DIR/NAME into the absolute paths and check every file at time
 * `now` (seconds since the epoch; 0: the current time). 0, or -1 with one
 * line in msg naming the file and the reason. */
int pamhil_security_load(struct pamhil_security *sec, const char *dir_name, time_t now,
			 char *msg, size_t len);

/* Set the dds.sec.* properties (file: URIs) of a loaded identity on qos. */
void pamhil_security_set_qos(const struct pamhil_security *sec, dds_qos_t *qos);

/* A participant on `domain`, secured by `dir_name` unless it is NULL or "".
 * >0, or <0 with one line in msg (a file's problem, or the DDS error). */
dds_entity_t pamhil_participant_create(dds_domainid_t domain, const char *dir_name, char *msg,
				       size_t len);

#endif /* PAMHIL_SECURITY_H */
