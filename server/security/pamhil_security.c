/* pamhil_security.c - the files of `--security DIR/NAME` checked with OpenSSL,
 * and the DDS Security participant properties (pamhil_security.h).
 */
#include <errno.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>
#include <openssl/x509v3.h>

#include <dds/security/dds_security_api_defs.h>

#include "pamhil_security.h"

#define DOC_MAX (256 * 1024) /* a governance or permissions document */

static int failf(char *msg, size_t len, const char *file, const char *fmt, ...)
{
	char why[PAMHIL_SECURITY_MSG_MAX];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(why, sizeof why, fmt, ap);
	va_end(ap);
	snprintf(msg, len, "security: %s: %s", file, why);
	return -1;
}

/* the last OpenSSL error as text, or `fallback` */
static const char *ssl_reason(const char *fallback)
{
	static _Thread_local char buf[160];
	unsigned long e = ERR_peek_last_error();
	ERR_clear_error();
	if (e == 0)
		return fallback;
	const char *r = ERR_reason_error_string(e);
	snprintf(buf, sizeof buf, "%s", r ? r : fallback);
	return buf;
}

/* a regular, readable file; the error says which of missing / unreadable */
static int check_file(const char *path, char *msg, size_t len)
{
	struct stat st;
	if (stat(path, &st) != 0)
		return failf(msg, len, path, "%s", errno == ENOENT ? "missing" : strerror(errno));
	if (!S_ISREG(st.st_mode))
		return failf(msg, len, path, "not a regular file");
	if (st.st_size == 0)
		return failf(msg, len, path, "empty (corrupt)");
	FILE *f = fopen(path, "r");
	if (f == NULL)
		return failf(msg, len, path, "cannot read: %s", strerror(errno));
	fclose(f);
	return 0;
}

static int join(char *dst, size_t cap, const char *dir, const char *name)
{
	int n = snprintf(dst, cap, "%s/%s", dir, name);
	return n < 0 || (size_t)n >= cap ? -1 : 0;
}

static int resolve_paths(struct pamhil_security *sec, const char *dir_name, char *msg, size_t len)
{
	char id[PATH_MAX], dir[PATH_MAX];
	if (dir_name == NULL || dir_name[0] == '\0' || strlen(dir_name) >= sizeof id - 32)
		return failf(msg, len, "--security", "expected DIR/NAME (at most %zu characters)",
			     sizeof id - 33);
	if (realpath(dir_name, id) == NULL) {
		if (errno == ENOENT)
			return failf(msg, len, dir_name, "missing (expected DIR/NAME made by pamhil-keys add)");
		return failf(msg, len, dir_name, "%s", strerror(errno));
	}
	struct stat st;
	if (stat(id, &st) != 0 || !S_ISDIR(st.st_mode))
		return failf(msg, len, dir_name, "not a directory (expected DIR/NAME made by pamhil-keys add)");
	snprintf(dir, sizeof dir, "%s", id);
	char *slash = strrchr(dir, '/');
	if (slash == NULL || slash == dir)
		return failf(msg, len, dir_name, "expected DIR/NAME, not a top-level directory");
	*slash = '\0';
	if (join(sec->crl, sizeof sec->crl, dir, "crl.pem"))
		return failf(msg, len, dir_name, "path too long");
	if (access(sec->crl, F_OK) != 0)
		sec->crl[0] = '\0';
	if (join(sec->ca, sizeof sec->ca, dir, "ca.pem") ||
	    join(sec->permissions_ca, sizeof sec->permissions_ca, dir, "permissions-ca.pem") ||
	    join(sec->governance, sizeof sec->governance, dir, "governance.p7s") ||
	    join(sec->cert, sizeof sec->cert, id, "cert.pem") ||
	    join(sec->key, sizeof sec->key, id, "key.pem") ||
	    join(sec->permissions, sizeof sec->permissions, id, "permissions.p7s"))
		return failf(msg, len, dir_name, "path too long");
	return 0;
}

static X509 *read_cert(const char *path, char *msg, size_t len)
{
	if (check_file(path, msg, len) != 0)
		return NULL;
	FILE *f = fopen(path, "r");
	if (f == NULL) {
		failf(msg, len, path, "cannot read: %s", strerror(errno));
		return NULL;
	}
	X509 *x = PEM_read_X509(f, NULL, NULL, NULL);
	fclose(f);
	if (x == NULL)
		failf(msg, len, path, "corrupt: not a PEM certificate (%s)", ssl_reason("no certificate"));
	return x;
}

static void asn1_text(const ASN1_TIME *t, char *buf, size_t cap)
{
	BIO *b = BIO_new(BIO_s_mem());
	buf[0] = '\0';
	if (b == NULL)
		return;
	if (ASN1_TIME_print(b, t) > 0) {
		int n = BIO_read(b, buf, (int)cap - 1);
		buf[n > 0 ? n : 0] = '\0';
	}
	BIO_free(b);
}

static int check_dates(const X509 *x, const char *path, time_t now, char *msg, size_t len)
{
	char when[64];
	const ASN1_TIME *nb = X509_get0_notBefore(x), *na = X509_get0_notAfter(x);
	if (X509_cmp_time(nb, &now) > 0) {
		asn1_text(nb, when, sizeof when);
		return failf(msg, len, path, "not yet valid (valid from %s)", when);
	}
	if (X509_cmp_time(na, &now) <= 0) {
		asn1_text(na, when, sizeof when);
		return failf(msg, len, path, "expired (valid until %s)", when);
	}
	return 0;
}

static int check_signed_by(X509 *x, X509 *ca, const char *path, const char *ca_path, char *msg,
			   size_t len)
{
	EVP_PKEY *pub = X509_get0_pubkey(ca);
	if (pub == NULL || X509_verify(x, pub) != 1) {
		ERR_clear_error();
		return failf(msg, len, path, "wrongly signed: not issued by the CA %s", ca_path);
	}
	return 0;
}

static int check_key(const char *path, X509 *cert, const char *cert_path, char *msg, size_t len)
{
	if (check_file(path, msg, len) != 0)
		return -1;
	FILE *f = fopen(path, "r");
	if (f == NULL)
		return failf(msg, len, path, "cannot read: %s", strerror(errno));
	EVP_PKEY *k = PEM_read_PrivateKey(f, NULL, NULL, (void *)"");
	fclose(f);
	if (k == NULL)
		return failf(msg, len, path, "corrupt: not an unencrypted PEM private key (%s)",
			     ssl_reason("no key"));
	int ok = X509_check_private_key(cert, k);
	EVP_PKEY_free(k);
	ERR_clear_error();
	if (ok != 1)
		return failf(msg, len, path, "does not match the certificate %s", cert_path);
	return 0;
}

/* verify an S/MIME document against the CA; its content (text/plain header
 * stripped) into doc. */
static int verify_smime(const char *path, X509 *ca, const char *ca_path, time_t now, char *doc,
			size_t cap, char *msg, size_t len)
{
	if (check_file(path, msg, len) != 0)
		return -1;
	BIO *in = BIO_new_file(path, "r"), *content = NULL, *out = BIO_new(BIO_s_mem());
	PKCS7 *p7 = in ? SMIME_read_PKCS7(in, &content) : NULL;
	int rc = -1;
	if (p7 == NULL || out == NULL) {
		failf(msg, len, path, "corrupt: not an S/MIME signed document (%s)",
		      ssl_reason("unreadable"));
		goto out;
	}
	/* the signer must be the CA itself, not any certificate it issued
	 * (PKCS7_NOINTERN: the certificates inside the document are not
	 * candidates; an identity's own key cannot sign its permissions) */
	X509_STORE *store = X509_STORE_new();
	STACK_OF(X509) *signers = sk_X509_new_null();
	int ok = 0;
	if (store != NULL && signers != NULL && X509_STORE_add_cert(store, ca) == 1 &&
	    sk_X509_push(signers, ca) > 0) {
		X509_VERIFY_PARAM_set_time(X509_STORE_get0_param(store), now);
		ok = PKCS7_verify(p7, signers, store, content, out, PKCS7_TEXT | PKCS7_NOINTERN);
	}
	sk_X509_free(signers);
	X509_STORE_free(store);
	if (ok != 1) {
		failf(msg, len, path, "wrongly signed: its signature does not verify against the CA %s (%s)",
		      ca_path, ssl_reason("bad signature"));
		goto out;
	}
	int n = BIO_read(out, doc, (int)cap - 1);
	doc[n > 0 ? n : 0] = '\0';
	if (n <= 0 || (size_t)n >= cap - 1) {
		failf(msg, len, path, "corrupt: signed content empty or longer than %zu bytes", cap - 2);
		goto out;
	}
	rc = 0;
out:
	PKCS7_free(p7);
	BIO_free(content);
	BIO_free(in);
	BIO_free(out);
	return rc;
}

/* the text between <tag> and </tag>, trimmed; -1 if absent */
static int xml_element(const char *doc, const char *tag, char *out, size_t cap)
{
	char open[64], close[64];
	snprintf(open, sizeof open, "<%s>", tag);
	snprintf(close, sizeof close, "</%s>", tag);
	const char *a = strstr(doc, open);
	if (a == NULL)
		return -1;
	a += strlen(open);
	const char *b = strstr(a, close);
	if (b == NULL)
		return -1;
	while (a < b && (*a == ' ' || *a == '\n' || *a == '\r' || *a == '\t'))
		a++;
	while (b > a && (b[-1] == ' ' || b[-1] == '\n' || b[-1] == '\r' || b[-1] == '\t'))
		b--;
	if ((size_t)(b - a) >= cap)
		return -1;
	memcpy(out, a, (size_t)(b - a));
	out[b - a] = '\0';
	return 0;
}

/* "YYYY-MM-DDTHH:MM:SS" (UTC, as DDS Security's permissions give it) */
static int parse_xml_time(const char *s, time_t *out)
{
	struct tm tm;
	memset(&tm, 0, sizeof tm);
	const char *end = strptime(s, "%Y-%m-%dT%H:%M:%S", &tm);
	if (end == NULL || (*end != '\0' && *end != 'Z' && *end != '.' && *end != '+'))
		return -1;
	*out = timegm(&tm);
	return 0;
}

static int cert_subject(X509 *cert, char *out, size_t cap)
{
	BIO *b = BIO_new(BIO_s_mem());
	if (b == NULL)
		return -1;
	X509_NAME_print_ex(b, X509_get_subject_name(cert), 0, XN_FLAG_RFC2253);
	int n = BIO_read(b, out, (int)cap - 1);
	BIO_free(b);
	out[n > 0 ? n : 0] = '\0';
	return n > 0 ? 0 : -1;
}

static int check_permissions_doc(const char *doc, const char *path, X509 *cert,
				 const char *cert_path, time_t now, char *msg, size_t len)
{
	char subject[512], want[512], nb[64], na[64];
	time_t t0, t1;
	if (xml_element(doc, "subject_name", subject, sizeof subject) != 0)
		return failf(msg, len, path, "corrupt: no <subject_name>");
	if (cert_subject(cert, want, sizeof want) != 0 || strcmp(subject, want) != 0)
		return failf(msg, len, path, "subject '%s' is not the certificate's '%s' (%s)", subject,
			     want, cert_path);
	if (xml_element(doc, "not_before", nb, sizeof nb) != 0 || parse_xml_time(nb, &t0) != 0 ||
	    xml_element(doc, "not_after", na, sizeof na) != 0 || parse_xml_time(na, &t1) != 0)
		return failf(msg, len, path, "corrupt: <validity> needs <not_before> and <not_after> "
			     "as YYYY-MM-DDTHH:MM:SS");
	if (now < t0)
		return failf(msg, len, path, "not yet valid (valid from %s UTC)", nb);
	if (now >= t1)
		return failf(msg, len, path, "expired (valid until %s UTC)", na);
	return 0;
}

/* DIR/crl.pem, when there is one: signed by the CA, and not listing cert */
static int check_revoked(const struct pamhil_security *sec, X509 *ca, X509 *cert, char *msg, size_t len)
{
	if (sec->crl[0] == '\0')
		return 0;
	if (check_file(sec->crl, msg, len) != 0)
		return -1;
	FILE *f = fopen(sec->crl, "r");
	if (f == NULL)
		return failf(msg, len, sec->crl, "cannot read: %s", strerror(errno));
	X509_CRL *crl = PEM_read_X509_CRL(f, NULL, NULL, NULL);
	fclose(f);
	if (crl == NULL)
		return failf(msg, len, sec->crl, "corrupt: not a PEM CRL (%s)", ssl_reason("no CRL"));
	int rc = 0;
	X509_REVOKED *rev = NULL;
	EVP_PKEY *pub = X509_get0_pubkey(ca);
	if (pub == NULL || X509_CRL_verify(crl, pub) != 1)
		rc = failf(msg, len, sec->crl, "wrongly signed: not issued by the CA %s", sec->ca);
	else if (X509_CRL_get0_by_cert(crl, &rev, cert) == 1)
		rc = failf(msg, len, sec->cert, "revoked (listed in %s)", sec->crl);
	X509_CRL_free(crl);
	ERR_clear_error();
	return rc;
}

static int check_identity(const struct pamhil_security *sec, X509 *ca, X509 *pca, time_t now,
			  char *msg, size_t len)
{
	X509 *cert = read_cert(sec->cert, msg, len);
	if (cert == NULL)
		return -1;
	char *doc = malloc(DOC_MAX);
	int rc = -1;
	if (doc == NULL) {
		failf(msg, len, sec->permissions, "out of memory");
		goto out;
	}
	if (check_signed_by(cert, ca, sec->cert, sec->ca, msg, len) != 0 ||
	    check_dates(cert, sec->cert, now, msg, len) != 0 ||
	    check_revoked(sec, ca, cert, msg, len) != 0 ||
	    check_key(sec->key, cert, sec->cert, msg, len) != 0 ||
	    verify_smime(sec->governance, pca, sec->permissions_ca, now, doc, DOC_MAX, msg, len) != 0)
		goto out;
	if (strstr(doc, "<domain_access_rules>") == NULL) {
		failf(msg, len, sec->governance, "corrupt: not a governance document (no <domain_access_rules>)");
		goto out;
	}
	if (verify_smime(sec->permissions, pca, sec->permissions_ca, now, doc, DOC_MAX, msg, len) != 0 ||
	    check_permissions_doc(doc, sec->permissions, cert, sec->cert, now, msg, len) != 0)
		goto out;
	rc = 0;
out:
	free(doc);
	X509_free(cert);
	return rc;
}

int pamhil_security_resolve(struct pamhil_security *sec, const char *dir_name, char *msg, size_t len)
{
	memset(sec, 0, sizeof *sec);
	return resolve_paths(sec, dir_name, msg, len);
}

/* a CA certificate: present, parses, self-signed, within its dates */
static X509 *read_ca(const char *path, time_t now, char *msg, size_t len)
{
	X509 *ca = read_cert(path, msg, len);
	if (ca == NULL)
		return NULL;
	if (X509_check_issued(ca, ca) != X509_V_OK) {
		failf(msg, len, path, "not a self-signed CA certificate");
		X509_free(ca);
		return NULL;
	}
	if (check_dates(ca, path, now, msg, len) != 0) {
		X509_free(ca);
		return NULL;
	}
	return ca;
}

int pamhil_security_load(struct pamhil_security *sec, const char *dir_name, time_t now,
			 char *msg, size_t len)
{
	if (now == 0)
		now = time(NULL);
	if (pamhil_security_resolve(sec, dir_name, msg, len) != 0)
		return -1;
	X509 *ca = read_ca(sec->ca, now, msg, len), *pca = NULL;
	int rc = -1;
	if (ca == NULL)
		goto out;
	pca = read_ca(sec->permissions_ca, now, msg, len);
	if (pca == NULL)
		goto out;
	if (X509_cmp(ca, pca) == 0) {
		failf(msg, len, sec->permissions_ca, "the same certificate as the identity CA %s: any "
		      "identity could sign its own permissions (pamhil-keys init makes two CAs)", sec->ca);
		goto out;
	}
	rc = check_identity(sec, ca, pca, now, msg, len);
out:
	X509_free(pca);
	X509_free(ca);
	ERR_clear_error();
	return rc;
}

static void set_file_prop(dds_qos_t *qos, const char *name, const char *path)
{
	char uri[PATH_MAX + 8];
	snprintf(uri, sizeof uri, "file:%s", path);
	dds_qset_prop(qos, name, uri);
}

/* Cyclone requires the plugins' names with the QoS (not with the XML); a bare
 * name is what Debian's loader finds in libddsc0debian/ */
static void set_plugins(dds_qos_t *qos)
{
	dds_qset_prop(qos, DDS_SEC_PROP_AUTH_LIBRARY_PATH, "dds_security_auth");
	dds_qset_prop(qos, DDS_SEC_PROP_AUTH_LIBRARY_INIT, "init_authentication");
	dds_qset_prop(qos, DDS_SEC_PROP_AUTH_LIBRARY_FINALIZE, "finalize_authentication");
	dds_qset_prop(qos, DDS_SEC_PROP_CRYPTO_LIBRARY_PATH, "dds_security_crypto");
	dds_qset_prop(qos, DDS_SEC_PROP_CRYPTO_LIBRARY_INIT, "init_crypto");
	dds_qset_prop(qos, DDS_SEC_PROP_CRYPTO_LIBRARY_FINALIZE, "finalize_crypto");
	dds_qset_prop(qos, DDS_SEC_PROP_ACCESS_LIBRARY_PATH, "dds_security_ac");
	dds_qset_prop(qos, DDS_SEC_PROP_ACCESS_LIBRARY_INIT, "init_access_control");
	dds_qset_prop(qos, DDS_SEC_PROP_ACCESS_LIBRARY_FINALIZE, "finalize_access_control");
}

void pamhil_security_set_qos(const struct pamhil_security *sec, dds_qos_t *qos)
{
	set_plugins(qos);
	set_file_prop(qos, DDS_SEC_PROP_AUTH_IDENTITY_CA, sec->ca);
	set_file_prop(qos, DDS_SEC_PROP_AUTH_IDENTITY_CERT, sec->cert);
	set_file_prop(qos, DDS_SEC_PROP_AUTH_PRIV_KEY, sec->key);
	set_file_prop(qos, DDS_SEC_PROP_ACCESS_PERMISSIONS_CA, sec->permissions_ca);
	set_file_prop(qos, DDS_SEC_PROP_ACCESS_GOVERNANCE, sec->governance);
	set_file_prop(qos, DDS_SEC_PROP_ACCESS_PERMISSIONS, sec->permissions);
	/* Cyclone's own CRL property: peers whose certificates it lists are
	 * refused in the handshake too */
	if (sec->crl[0] != '\0')
		set_file_prop(qos, ORG_ECLIPSE_CYCLONEDDS_SEC_AUTH_CRL, sec->crl);
}

dds_entity_t pamhil_participant_create(dds_domainid_t domain, const char *dir_name, char *msg,
				       size_t len)
{
	dds_entity_t pp;
	if (dir_name == NULL || dir_name[0] == '\0') {
		pp = dds_create_participant(domain, NULL, NULL);
		if (pp < 0)
			snprintf(msg, len, "cannot start DDS on domain %u: %s", (unsigned)domain,
				 dds_strretcode(pp));
		return pp;
	}
	if (domain > PAMHIL_SECURITY_DOMAIN_MAX) {
		snprintf(msg, len, "security: domain %u: the governance covers domains 0..%u only",
			 (unsigned)domain, PAMHIL_SECURITY_DOMAIN_MAX);
		return DDS_RETCODE_BAD_PARAMETER;
	}
	struct pamhil_security sec;
	if (pamhil_security_load(&sec, dir_name, 0, msg, len) != 0)
		return DDS_RETCODE_BAD_PARAMETER;
	dds_qos_t *qos = dds_create_qos();
	if (qos == NULL) {
		snprintf(msg, len, "security: out of memory");
		return DDS_RETCODE_OUT_OF_RESOURCES;
	}
	pamhil_security_set_qos(&sec, qos);
	pp = dds_create_participant(domain, qos, NULL);
	dds_delete_qos(qos);
	if (pp < 0)
		snprintf(msg, len, "security: DDS Security refused the participant for %s on domain %u: "
			 "%s (Cyclone's reason is on stderr)", dir_name, (unsigned)domain, dds_strretcode(pp));
	return pp;
}
