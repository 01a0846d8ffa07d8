#!/bin/bash
# pamhil-keys - the DDS Security files of a pamhil installation, made with openssl
# (docs/security.md).
#
#   pamhil-keys init DIR [--force]
#   pamhil-keys add DIR NAME ROLE [--days N] [--force]
#   pamhil-keys revoke DIR NAME
#   pamhil-keys --help
#
# Layout of DIR (what `--security DIR/NAME` reads):
#   DIR/ca.pem DIR/ca.key          the identity CA: signs the certificates (EC P-256)
#   DIR/permissions-ca.pem .key    the permissions CA: signs governance and permissions
#   DIR/governance.xml .p7s        the governance, signed by the permissions CA (S/MIME)
#   DIR/NAME/cert.pem key.pem      NAME's identity, signed by the CA
#   DIR/NAME/permissions.xml .p7s  NAME's permissions for ROLE, signed by the permissions CA
#   DIR/crl.pem                    the certificates revoked, signed by the CA (after a revoke)
#   DIR/ca-db/                     openssl ca's database (serials, issued certificates)
set -euo pipefail

prog=pamhil-keys
ROLES="server controller operator observer"
DOMAIN_MAX=230 # the highest domain id Cyclone 0.10's governance parser accepts

die() { echo "$prog: $*" >&2; exit 1; }

usage() {
	cat <<'EOF'
pamhil-keys - DDS Security keys, certificates, governance and permissions for pamhil

  pamhil-keys init DIR [--force]
      create the identity CA (EC P-256, DIR/ca.pem, DIR/ca.key), the permissions
      CA (DIR/permissions-ca.pem, .key: a CA of its own, so that no identity's key
      can sign permissions) and the signed governance
      (DIR/governance.p7s): authentication required, discovery, liveliness,
      metadata and data encrypted on every pamhil topic, every domain.
  pamhil-keys add DIR NAME ROLE [--days N] [--force]
      create the identity NAME (DIR/NAME/key.pem, cert.pem signed by the CA) and
      its signed permissions (DIR/NAME/permissions.p7s) for ROLE, valid N days
      from now (default 365; 0: expired at once).
      ROLE: server      publishes the state topics, reads the commands
            controller  publishes ValveCommand, OperatorInput, StepRequest; reads the state
            operator    a controller that also publishes ServerCommand and Disturbance
            observer    reads every topic, publishes nothing
  pamhil-keys revoke DIR NAME
      revoke NAME's certificate: DIR/crl.pem (signed by the CA) lists it; every
      program whose DIR has crl.pem refuses it, locally and in the handshake.
      Copy the new crl.pem to every machine.
  --force   replace files that exist (otherwise an existing file is an error)

Programs take `--security DIR/NAME` (pamhild also `[dds] security = DIR/NAME`).
EOF
}

# topics of idl/pamhil_topics.c
T_STATE="pamhil_PlantState pamhil_ServerStatus pamhil_SafetyEvent pamhil_StepReply pamhil_Reference"
T_CONTROL="pamhil_ValveCommand pamhil_OperatorInput pamhil_StepRequest"
T_OPERATE="pamhil_ServerCommand pamhil_Disturbance"

need_openssl() {
	command -v openssl >/dev/null 2>&1 || die "openssl not found (apt-get install openssl)"
}

# refuse to overwrite unless --force
check_new() {
	local f
	for f in "$@"; do
		if [ -e "$f" ] && [ "$force" != 1 ]; then
			die "$f exists (use --force to replace it)"
		fi
	done
}

run_openssl() {
	local out
	if ! out=$(openssl "$@" 2>&1); then
		die "openssl $1 failed: $(printf '%s' "$out" | grep -v '^\s*$' | tail -n 1)"
	fi
}

# the permissions CA signs the S/MIME documents itself: digitalSignature as well
ca_ext() {
	cat <<'EOF'
[req]
distinguished_name = dn
prompt = no
[dn]
O = pamhil
CN = pamhil CA
[v3_ca]
basicConstraints = critical, CA:true
keyUsage = critical, keyCertSign, cRLSign, digitalSignature
subjectKeyIdentifier = hash
[v3_perm]
basicConstraints = critical, CA:true
keyUsage = critical, digitalSignature, keyCertSign
subjectKeyIdentifier = hash
[ca]
default_ca = pamhil
[pamhil]
dir = DIRPLACE
database = $dir/ca-db/index.txt
serial = $dir/ca-db/serial
new_certs_dir = $dir/ca-db/certs
certificate = $dir/ca.pem
private_key = $dir/ca.key
default_md = sha256
policy = any
unique_subject = no
default_crl_days = 3650
crlnumber = $dir/ca-db/crlnumber
copy_extensions = none
x509_extensions = v3_id
[any]
organizationName = supplied
commonName = supplied
[v3_id]
basicConstraints = critical, CA:false
keyUsage = critical, digitalSignature, keyAgreement
subjectKeyIdentifier = hash
authorityKeyIdentifier = keyid
EOF
}

governance_xml() {
	cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>$DOMAIN_MAX</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>pamhil_*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
}

topics_xml() {
	local t
	echo "          <topics>"
	for t in "$@"; do
		echo "            <topic>$t</topic>"
	done
	echo "          </topics>"
}

# role -> "publish topics|subscribe topics"
role_topics() {
	case "$1" in
	server) echo "$T_STATE|$T_CONTROL $T_OPERATE" ;;
	controller) echo "$T_CONTROL|$T_STATE" ;;
	operator) echo "$T_CONTROL $T_OPERATE|$T_STATE" ;;
	observer) echo "|$T_STATE $T_CONTROL $T_OPERATE" ;;
	*) return 1 ;;
	esac
}

permissions_xml() { # name subject role not_before not_after
	local pubsub pub sub
	pubsub=$(role_topics "$3")
	pub=${pubsub%%|*}
	sub=${pubsub#*|}
	cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$1">
      <subject_name>$2</subject_name>
      <validity>
        <not_before>$4</not_before>
        <not_after>$5</not_after>
      </validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>$DOMAIN_MAX</max></id_range></domains>
EOF
	if [ -n "$pub" ]; then
		echo "        <publish>"
		# shellcheck disable=SC2086
		topics_xml $pub
		echo "        </publish>"
	fi
	echo "        <subscribe>"
	# shellcheck disable=SC2086
	topics_xml $sub
	echo "        </subscribe>"
	cat <<EOF
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
}

sign_smime() { # dir in out
	run_openssl smime -sign -text -in "$2" -out "$3" -signer "$1/permissions-ca.pem" -inkey "$1/permissions-ca.key"
}

cmd_init() {
	local dir=$1
	check_new "$dir/ca.pem" "$dir/ca.key" "$dir/permissions-ca.pem" "$dir/permissions-ca.key" "$dir/governance.p7s"
	mkdir -p "$dir" || die "$dir: cannot create the directory"
	[ -w "$dir" ] || die "$dir: not writable"
	mkdir -p "$dir/ca-db/certs"
	: >"$dir/ca-db/index.txt"
	openssl rand -hex 16 >"$dir/ca-db/serial"
	echo 01 >"$dir/ca-db/crlnumber"
	rm -f "$dir/crl.pem"
	ca_ext | sed "s|DIRPLACE|$(cd "$dir" && pwd)|" >"$dir/ca-db/openssl.cnf"
	(umask 077 && run_openssl ecparam -name prime256v1 -genkey -noout -out "$dir/ca.key")
	run_openssl req -new -x509 -config "$dir/ca-db/openssl.cnf" -extensions v3_ca \
		-key "$dir/ca.key" -sha256 -days 3650 -out "$dir/ca.pem"
	(umask 077 && run_openssl ecparam -name prime256v1 -genkey -noout -out "$dir/permissions-ca.key")
	run_openssl req -new -x509 -config "$dir/ca-db/openssl.cnf" -extensions v3_perm \
		-subj "/O=pamhil/CN=pamhil permissions CA" -key "$dir/permissions-ca.key" -sha256 -days 3650 \
		-out "$dir/permissions-ca.pem"
	governance_xml >"$dir/governance.xml"
	sign_smime "$dir" "$dir/governance.xml" "$dir/governance.p7s"
	echo "$prog: identity CA $dir/ca.pem, permissions CA $dir/permissions-ca.pem, governance $dir/governance.p7s"
}

# UTC time as openssl ca wants it and as the permissions XML wants it
ca_time() { date -u -d "@$1" +%Y%m%d%H%M%SZ; }
xml_time() { date -u -d "@$1" +%Y-%m-%dT%H:%M:%S; }

cmd_add() {
	local dir=$1 name=$2 role=$3 days=$4 start=$5
	[ -f "$dir/ca.pem" ] && [ -f "$dir/ca.key" ] && [ -f "$dir/permissions-ca.key" ] ||
		die "$dir: no CA (run: pamhil-keys init $dir)"
	[ -f "$dir/ca-db/openssl.cnf" ] || die "$dir/ca-db/openssl.cnf: missing (run: pamhil-keys init $dir --force)"
	case "$name" in
	'' | *[!A-Za-z0-9_.-]* | .*) die "NAME '$name': letters, digits, '_', '-', '.' only, not starting with '.'" ;;
	esac
	role_topics "$role" >/dev/null || die "ROLE '$role': must be one of: $ROLES"
	local id=$dir/$name
	check_new "$id/key.pem" "$id/cert.pem" "$id/permissions.p7s"
	mkdir -p "$id"
	local now t0 t1
	now=$(date -u +%s)
	t0=$((now + start))
	t1=$((t0 + days * 86400))
	(umask 077 && run_openssl ecparam -name prime256v1 -genkey -noout -out "$id/key.pem")
	run_openssl req -new -key "$id/key.pem" -subj "/O=pamhil/CN=$name" -out "$id/cert.csr"
	run_openssl ca -batch -notext -config "$dir/ca-db/openssl.cnf" -in "$id/cert.csr" \
		-out "$id/cert.pem" -startdate "$(ca_time "$t0")" -enddate "$(ca_time "$t1")"
	rm -f "$id/cert.csr"
	local subject
	subject=$(openssl x509 -in "$id/cert.pem" -noout -subject -nameopt RFC2253)
	subject=${subject#subject=}
	permissions_xml "$name" "$subject" "$role" "$(xml_time "$t0")" "$(xml_time "$t1")" \
		>"$id/permissions.xml"
	sign_smime "$dir" "$id/permissions.xml" "$id/permissions.p7s"
	echo "$prog: $role $id (subject $subject, valid $(xml_time "$t0") to $(xml_time "$t1") UTC)"
}

cmd_revoke() {
	local dir=$1 name=$2
	[ -f "$dir/ca.key" ] && [ -f "$dir/ca-db/openssl.cnf" ] || die "$dir: no CA (run: pamhil-keys init $dir)"
	[ -f "$dir/$name/cert.pem" ] || die "$dir/$name/cert.pem: missing (no identity $name)"
	[ -f "$dir/ca-db/crlnumber" ] || echo 01 >"$dir/ca-db/crlnumber"
	local out
	if ! out=$(openssl ca -config "$dir/ca-db/openssl.cnf" -revoke "$dir/$name/cert.pem" 2>&1); then
		case "$out" in
		*"Already revoked"* | *"already revoked"*) ;;
		*) die "openssl ca -revoke failed: $(printf '%s' "$out" | grep -v '^\s*$' | tail -n 1)" ;;
		esac
	fi
	run_openssl ca -config "$dir/ca-db/openssl.cnf" -gencrl -out "$dir/crl.pem"
	echo "$prog: $dir/$name revoked; $dir/crl.pem lists $(openssl crl -in "$dir/crl.pem" -noout -text | grep -c 'Serial Number') certificate(s): copy it to every machine"
}

main() {
	force=0
	local days=365 start=0 pos=()
	while [ $# -gt 0 ]; do
		case "$1" in
		-h | --help) usage; exit 0 ;;
		--force) force=1 ;;
		--days)
			[ $# -ge 2 ] || die "--days: needs a number of days"
			[[ "$2" =~ ^[0-9]+$ ]] && [ "$2" -le 36500 ] || die "--days '$2': must be an integer in [0, 36500]"
			days=$2; shift ;;
		--start-offset)
			# seconds from now at which the identity becomes valid (negative: backdated); tests
			[ $# -ge 2 ] || die "--start-offset: needs seconds"
			[[ "$2" =~ ^-?[0-9]+$ ]] || die "--start-offset '$2': must be an integer (seconds)"
			start=$2; shift ;;
		-*) die "unknown option '$1' (pamhil-keys --help)" ;;
		*) pos+=("$1") ;;
		esac
		shift
	done
	need_openssl
	case "${pos[0]:-}" in
	init)
		[ ${#pos[@]} -eq 2 ] || die "usage: pamhil-keys init DIR [--force]"
		cmd_init "${pos[1]}" ;;
	add)
		[ ${#pos[@]} -eq 4 ] || die "usage: pamhil-keys add DIR NAME ROLE [--days N] [--force]"
		cmd_add "${pos[1]}" "${pos[2]}" "${pos[3]}" "$days" "$start" ;;
	revoke)
		[ ${#pos[@]} -eq 3 ] || die "usage: pamhil-keys revoke DIR NAME"
		cmd_revoke "${pos[1]}" "${pos[2]}" ;;
	'') usage >&2; exit 2 ;;
	*) die "unknown command '${pos[0]}' (init, add, revoke; pamhil-keys --help)" ;;
	esac
}

main "$@"
