#!/usr/bin/env bash
# Makes what rotorguard's DDS Security profile needs (--security DIR,
# $ROTORGUARD_SECURITY_DIR), with openssl:
#   ca.cert.pem, ca.key.pem     one CA: it signs the identities, the governance
#                               and the permissions (keep ca.key.pem off the
#                               vehicles; the services need only ca.cert.pem)
#   governance.p7s              every domain: no unauthenticated participant,
#                               every topic's readers and writers checked,
#                               discovery, liveliness, metadata and data
#                               encrypted, whole RTPS messages signed
#   NAME.cert.pem, NAME.key.pem one identity per service (CN=rotorguard-NAME)
#   NAME.permissions.p7s        what NAME may publish and read, signed
#
# Who may do what (deploy/security/permissions.tsv, the one place it is said):
# each identity publishes only its own topics; the IMU (imu, imu/batch) is read
# only by inference, recorder, monitor and echo; every other topic may be read
# by every identity. So only the fault injector may publish fault commands.
#
#   deploy/security/make_pki.sh OUT_DIR [DAYS]
#
# OUT_DIR must not exist (keys are never overwritten). DAYS: validity of the
# certificates and permissions (default 365).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
out=${1:?usage: make_pki.sh OUT_DIR [DAYS]}
days=${2:-365}
[[ $days =~ ^[0-9]+$ && $days -gt 0 ]] || { echo "make_pki.sh: DAYS must be a positive integer, not '$days'" >&2; exit 2; }
command -v openssl >/dev/null || { echo "make_pki.sh: openssl is not installed (apt-get install openssl)" >&2; exit 2; }
[[ -e $out ]] && { echo "make_pki.sh: $out exists; choose a new directory (keys are never overwritten)" >&2; exit 2; }
table=$here/permissions.tsv
[[ -f $table ]] || { echo "make_pki.sh: no $table" >&2; exit 2; }
mkdir -p "$out"
chmod 700 "$out"
cd "$out"
umask 077

ec_key() { openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 -out "$1" 2>/dev/null; }
sign() {  # IN.xml OUT.p7s: S/MIME, the form DDS Security reads
  openssl smime -sign -in "$1" -text -out "$2" -signer ca.cert.pem -inkey ca.key.pem
}

ec_key ca.key.pem
openssl req -x509 -new -key ca.key.pem -out ca.cert.pem -days "$days" -sha256 \
  -subj "/O=rotorguard/CN=rotorguard CA" 2>/dev/null

cat >governance.xml <<'EOF'
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>232</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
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
sign governance.xml governance.p7s

# A day back: a host whose clock is a little behind the CA's still accepts them.
not_before=$(date -u -d "-1 day" +%Y-%m-%dT%H:%M:%S)
not_after=$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)
topics() {  # "a,b,c" -> <topic> elements; each topic ends the name, after any prefix
  local IFS=,
  for t in $1; do printf '            <topic>*%s</topic>\n' "$t"; done
}
n=0
while IFS=$'\t' read -r name publishes reads_imu; do
  [[ -z $name || $name == \#* ]] && continue
  subject="CN=rotorguard-$name,O=rotorguard"
  ec_key "$name.key.pem"
  openssl req -new -key "$name.key.pem" -subj "/O=rotorguard/CN=rotorguard-$name" -out "$name.csr" 2>/dev/null
  openssl x509 -req -in "$name.csr" -CA ca.cert.pem -CAkey ca.key.pem -CAcreateserial -days "$days" -sha256 \
    -out "$name.cert.pem" 2>/dev/null
  rm "$name.csr"
  deny=""
  if [[ $reads_imu != yes ]]; then
    deny="      <deny_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <subscribe><topics><topic>*imu</topic><topic>*imu/batch</topic></topics></subscribe>
      </deny_rule>"
  fi
  publish=""
  if [[ $publishes != - ]]; then
    publish="        <publish>
          <topics>
$(topics "$publishes")
          </topics>
        </publish>"
  fi
  cat >"$name.permissions.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="rotorguard-$name">
      <subject_name>$subject</subject_name>
      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>
$deny
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
$publish
        <subscribe><topics><topic>*</topic></topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  sign "$name.permissions.xml" "$name.permissions.p7s"
  n=$((n + 1))
done <"$table"
rm -f ca.cert.srl
chmod 644 ./*.cert.pem ./*.p7s ./*.xml
echo "make_pki.sh: $out: a CA, the governance and $n identities ($(cut -f1 "$table" | grep -v '^#' | tr '\n' ' '))"
