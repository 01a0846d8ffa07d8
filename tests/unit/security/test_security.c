/* test_security.c - the checks of `--security DIR/NAME` (server/security/pamhil_security.c)
 * on files that pamhil-keys makes at test time: a good identity passes, and
 * every missing, expired, not yet valid, corrupt, mismatched or wrongly signed
 * file is refused with one line naming the file and the reason.
 *
 *   test_security PAMHIL_KEYS
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <cmocka.h>
#include <dds/security/dds_security_api_defs.h>

#include "pamhil_security.h"

static const char *keys_prog;
static char top[256]; /* a temporary directory: top/k (the CA), top/other (another CA) */

static int sh(const char *fmt, ...)
{
	char cmd[2048];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(cmd, sizeof cmd, fmt, ap);
	va_end(ap);
	return system(cmd);
}

static int setup_keys(void **state)
{
	(void)state;
	snprintf(top, sizeof top, "/tmp/pamhil-sec-test-XXXXXX");
	if (mkdtemp(top) == NULL)
		return -1;
	const char *q = " >/dev/null";
	if (sh("bash %s init %s/k%s", keys_prog, top, q) || sh("bash %s init %s/other%s", keys_prog, top, q) ||
	    sh("bash %s add %s/k ctl controller%s", keys_prog, top, q) ||
	    sh("bash %s add %s/k obs observer%s", keys_prog, top, q) ||
	    sh("bash %s add %s/k old controller --days 1 --start-offset -172800%s", keys_prog, top, q) ||
	    sh("bash %s add %s/k soon controller --start-offset 86400%s", keys_prog, top, q) ||
	    sh("bash %s add %s/other stranger controller%s", keys_prog, top, q))
		return -1;
	return 0;
}

static int teardown_keys(void **state)
{
	(void)state;
	return sh("rm -rf %s", top);
}

/* a fresh copy of identity `from` (of CA dir `ca`) as top/k/NAME */
static void copy_identity(const char *ca, const char *from, const char *name)
{
	assert_int_equal(sh("rm -rf %s/k/%s && cp -r %s/%s/%s %s/k/%s", top, name, top, ca, from, top, name), 0);
}

/* load top/k/NAME; expect failure with every `want` in the message */
static void expect_refused(const char *name, time_t now, const char *want1, const char *want2)
{
	struct pamhil_security sec;
	char id[320], msg[PAMHIL_SECURITY_MSG_MAX];
	snprintf(id, sizeof id, "%s/k/%s", top, name);
	int rc = pamhil_security_load(&sec, id, now, msg, sizeof msg);
	if (rc == 0 || strstr(msg, want1) == NULL || (want2 && strstr(msg, want2) == NULL))
		fail_msg("%s: rc %d, message '%s' (wanted '%s' and '%s')", name, rc, msg, want1, want2 ? want2 : "");
	assert_null(strchr(msg, '\n'));
}

static void test_good_identity(void **state)
{
	(void)state;
	struct pamhil_security sec;
	char id[320], msg[PAMHIL_SECURITY_MSG_MAX] = "";
	snprintf(id, sizeof id, "%s/k/ctl", top);
	if (pamhil_security_load(&sec, id, 0, msg, sizeof msg) != 0)
		fail_msg("%s", msg);
	assert_non_null(strstr(sec.ca, "/k/ca.pem"));
	assert_non_null(strstr(sec.governance, "/k/governance.p7s"));
	assert_non_null(strstr(sec.permissions, "/k/ctl/permissions.p7s"));
	snprintf(id, sizeof id, "%s/k/obs", top);
	if (pamhil_security_load(&sec, id, 0, msg, sizeof msg) != 0)
		fail_msg("%s", msg);
}

static void test_qos_properties(void **state)
{
	(void)state;
	struct pamhil_security sec;
	char id[320], msg[PAMHIL_SECURITY_MSG_MAX];
	snprintf(id, sizeof id, "%s/k/ctl", top);
	assert_int_equal(pamhil_security_load(&sec, id, 0, msg, sizeof msg), 0);
	dds_qos_t *qos = dds_create_qos();
	pamhil_security_set_qos(&sec, qos);
	const char *names[] = {DDS_SEC_PROP_AUTH_IDENTITY_CA, DDS_SEC_PROP_AUTH_IDENTITY_CERT,
			       DDS_SEC_PROP_AUTH_PRIV_KEY, DDS_SEC_PROP_ACCESS_PERMISSIONS_CA,
			       DDS_SEC_PROP_ACCESS_GOVERNANCE, DDS_SEC_PROP_ACCESS_PERMISSIONS,
			       DDS_SEC_PROP_AUTH_LIBRARY_PATH};
	const char *ends[] = {"/k/ca.pem", "/k/ctl/cert.pem", "/k/ctl/key.pem", "/k/permissions-ca.pem",
			      "/k/governance.p7s", "/k/ctl/permissions.p7s", "dds_security_auth"};
	for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
		char *v = NULL;
		assert_true(dds_qget_prop(qos, names[i], &v));
		size_t n = strlen(v), m = strlen(ends[i]);
		assert_true(n >= m && strcmp(v + n - m, ends[i]) == 0);
		if (i < 6)
			assert_int_equal(strncmp(v, "file:/", 6), 0);
		dds_free(v);
	}
	dds_delete_qos(qos);
}

static void test_missing(void **state)
{
	(void)state;
	expect_refused("nobody", 0, "/k/nobody", "missing");
	const char *files[] = {"cert.pem", "key.pem", "permissions.p7s"};
	for (size_t i = 0; i < 3; i++) {
		copy_identity("k", "ctl", "m");
		assert_int_equal(sh("rm %s/k/m/%s", top, files[i]), 0);
		expect_refused("m", 0, files[i], "missing");
	}
	assert_int_equal(sh("mv %s/k/governance.p7s %s/gov.keep", top, top), 0);
	expect_refused("ctl", 0, "governance.p7s", "missing");
	assert_int_equal(sh("mv %s/gov.keep %s/k/governance.p7s", top, top), 0);
}

static void test_dates(void **state)
{
	(void)state;
	expect_refused("old", 0, "old/cert.pem", "expired");
	expect_refused("soon", 0, "soon/cert.pem", "not yet valid");
	/* the same identity at a time past its 365 days */
	expect_refused("ctl", time(NULL) + 400 * 86400, "ctl/cert.pem", "expired");
}

/* the permissions' own validity, re-signed by the right CA */
static void test_permissions_expired(void **state)
{
	(void)state;
	copy_identity("k", "ctl", "pexp");
	assert_int_equal(sh("sed -i 's|<not_after>.*</not_after>|<not_after>2001-01-01T00:00:00</not_after>|' "
			    "%s/k/pexp/permissions.xml && openssl smime -sign -text -in %s/k/pexp/permissions.xml "
			    "-out %s/k/pexp/permissions.p7s -signer %s/k/permissions-ca.pem -inkey %s/k/permissions-ca.key",
			    top, top, top, top, top), 0);
	expect_refused("pexp", 0, "pexp/permissions.p7s", "expired");
}

static void test_corrupt(void **state)
{
	(void)state;
	const char *files[] = {"cert.pem", "key.pem", "permissions.p7s"};
	for (size_t i = 0; i < 3; i++) {
		copy_identity("k", "ctl", "c");
		assert_int_equal(sh("echo garbage > %s/k/c/%s", top, files[i]), 0);
		expect_refused("c", 0, files[i], "corrupt");
	}
	copy_identity("k", "ctl", "c");
	assert_int_equal(sh(": > %s/k/c/key.pem", top), 0);
	expect_refused("c", 0, "key.pem", "empty");
}

static void test_wrongly_signed(void **state)
{
	(void)state;
	/* an identity of another CA */
	copy_identity("other", "stranger", "foreign");
	expect_refused("foreign", 0, "foreign/cert.pem", "wrongly signed");
	/* our certificate, permissions signed by another CA */
	copy_identity("k", "ctl", "w");
	assert_int_equal(sh("openssl smime -sign -text -in %s/k/w/permissions.xml -out %s/k/w/permissions.p7s "
			    "-signer %s/other/ca.pem -inkey %s/other/ca.key", top, top, top, top), 0);
	expect_refused("w", 0, "w/permissions.p7s", "wrongly signed");
	/* permissions signed by the identity's own key (its certificate chains to
	 * the CA, but it is not the CA) */
	copy_identity("k", "ctl", "self");
	assert_int_equal(sh("openssl smime -sign -text -in %s/k/self/permissions.xml -out %s/k/self/permissions.p7s "
			    "-signer %s/k/self/cert.pem -inkey %s/k/self/key.pem", top, top, top, top), 0);
	expect_refused("self", 0, "self/permissions.p7s", "wrongly signed");
	/* permissions signed by the identity CA, not the permissions CA */
	copy_identity("k", "ctl", "idca");
	assert_int_equal(sh("openssl smime -sign -text -in %s/k/idca/permissions.xml -out %s/k/idca/permissions.p7s "
			    "-signer %s/k/ca.pem -inkey %s/k/ca.key", top, top, top, top), 0);
	expect_refused("idca", 0, "idca/permissions.p7s", "wrongly signed");
	/* a changed governance: its signature no longer verifies */
	assert_int_equal(sh("cp %s/k/governance.p7s %s/gov.keep && sed -i 's|<enable_join_access_control>true|"
			    "<enable_join_access_control>fals|' %s/k/governance.p7s", top, top, top), 0);
	expect_refused("ctl", 0, "governance.p7s", "wrongly signed");
	assert_int_equal(sh("mv %s/gov.keep %s/k/governance.p7s", top, top), 0);
}

static void test_mismatch(void **state)
{
	(void)state;
	/* another identity's key */
	copy_identity("k", "ctl", "x");
	assert_int_equal(sh("cp %s/k/obs/key.pem %s/k/x/key.pem", top, top), 0);
	expect_refused("x", 0, "x/key.pem", "does not match");
	/* another identity's permissions: their subject is not the certificate's */
	copy_identity("k", "ctl", "x");
	assert_int_equal(sh("cp %s/k/obs/permissions.p7s %s/k/x/permissions.p7s", top, top), 0);
	expect_refused("x", 0, "x/permissions.p7s", "CN=obs,O=pamhil");
}

/* pamhil-keys revoke: the identity is refused, the others still pass, and
 * the CRL goes into the QoS for Cyclone's handshake */
static void test_revoked(void **state)
{
	(void)state;
	assert_int_equal(sh("bash %s init %s/r >/dev/null && bash %s add %s/r a controller >/dev/null && "
			    "bash %s add %s/r b controller >/dev/null && bash %s revoke %s/r a >/dev/null",
			    keys_prog, top, keys_prog, top, keys_prog, top, keys_prog, top), 0);
	struct pamhil_security sec;
	char id[320], msg[PAMHIL_SECURITY_MSG_MAX];
	snprintf(id, sizeof id, "%s/r/a", top);
	assert_int_not_equal(pamhil_security_load(&sec, id, 0, msg, sizeof msg), 0);
	if (strstr(msg, "r/a/cert.pem") == NULL || strstr(msg, "revoked") == NULL)
		fail_msg("%s", msg);
	snprintf(id, sizeof id, "%s/r/b", top);
	if (pamhil_security_load(&sec, id, 0, msg, sizeof msg) != 0)
		fail_msg("%s", msg);
	dds_qos_t *qos = dds_create_qos();
	pamhil_security_set_qos(&sec, qos);
	char *v = NULL;
	assert_true(dds_qget_prop(qos, ORG_ECLIPSE_CYCLONEDDS_SEC_AUTH_CRL, &v));
	assert_non_null(strstr(v, "/r/crl.pem"));
	dds_free(v);
	dds_delete_qos(qos);
	/* a CRL of another CA */
	assert_int_equal(sh("cp %s/r/crl.pem %s/crl.keep && bash %s add %s/other x controller >/dev/null && "
			    "bash %s revoke %s/other x >/dev/null && cp %s/other/crl.pem %s/r/crl.pem",
			    top, top, keys_prog, top, keys_prog, top, top, top), 0);
	assert_int_not_equal(pamhil_security_load(&sec, id, 0, msg, sizeof msg), 0);
	if (strstr(msg, "crl.pem") == NULL || strstr(msg, "wrongly signed") == NULL)
		fail_msg("%s", msg);
}

static void test_keys_never_overwritten(void **state)
{
	(void)state;
	assert_int_not_equal(sh("bash %s add %s/k ctl controller 2>/dev/null", keys_prog, top), 0);
	assert_int_not_equal(sh("bash %s init %s/k 2>/dev/null", keys_prog, top), 0);
	assert_int_not_equal(sh("bash %s add %s/k y admin 2>/dev/null", keys_prog, top), 0);
	assert_int_equal(sh("bash %s add %s/k obs observer --force >/dev/null", keys_prog, top), 0);
	struct pamhil_security sec;
	char id[320], msg[PAMHIL_SECURITY_MSG_MAX];
	snprintf(id, sizeof id, "%s/k/obs", top);
	if (pamhil_security_load(&sec, id, 0, msg, sizeof msg) != 0)
		fail_msg("%s", msg);
}

int main(int argc, char **argv)
{
	if (argc < 2) {
		fprintf(stderr, "usage: test_security PAMHIL_KEYS\n");
		return 2;
	}
	keys_prog = argv[1];
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_good_identity),
		cmocka_unit_test(test_qos_properties),
		cmocka_unit_test(test_missing),
		cmocka_unit_test(test_dates),
		cmocka_unit_test(test_permissions_expired),
		cmocka_unit_test(test_corrupt),
		cmocka_unit_test(test_wrongly_signed),
		cmocka_unit_test(test_mismatch),
		cmocka_unit_test(test_revoked),
		cmocka_unit_test(test_keys_never_overwritten),
	};
	return cmocka_run_group_tests(tests, setup_keys, teardown_keys);
}
