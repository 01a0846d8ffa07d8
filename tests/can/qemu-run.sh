#!/bin/bash
# qemu-run.sh - run programs against the real Linux SocketCAN stack inside a
# throw-away qemu VM. The host kernel of our machines has no CAN; Debian's
# kernel package has can.ko, can-raw.ko, vcan.ko ... This boots that kernel
# with a busybox initramfs (TCG, or KVM when /dev/kvm is usable), brings up
# vcan0 (classic CAN) and vcan1 (CAN FD, mtu 72), runs a guest script and
# exits with its status. Used by the meson suite "can" (tests/can/meson.build)
# and by hand, e.g. for the later pamhild rig-mode tests and benchmarks.
#
# Needs: qemu-system-x86 linux-image-amd64 busybox-static cpio kmod (can-utils
# for candump in the guest). Missing ones -> exit 77 (meson: SKIP) with a
# message saying which.
#
# Usage: qemu-run.sh [options] [-- GUEST_SHELL_COMMANDS]
#   -g FILE              guest script to run (else the commands after --)
#   -b PATH[:GUESTPATH]  add a binary; dynamic ones bring the libraries ldd names
#                        (default guest path /usr/local/bin/NAME)
#   -f PATH:GUESTPATH    add a file or directory
#   -e VAR=VALUE         environment variable for the guest script (repeatable),
#                        e.g. -e CYCLONEDDS_URI=file:///etc/cyclonedds-loopback.xml
#   -9 HOSTDIR           share HOSTDIR at /mnt/host (virtio-9p, read-write)
#   -m MB (512)  -s SMP (2)  -t TIMEOUT_S (300)  -k KERNEL (newest /boot/vmlinuz-*)
#   -M MODULE            load one more kernel module (and its dependencies)
#   -K                   keep the build dir (initramfs root, console log)
#   -q                   do not echo the guest console (the log is kept, see -K)
#   -Q "QEMU ARGS"       extra qemu arguments (word-split)
# In the guest: busybox sh runs its applets before files in PATH, so iproute2
# is /usr/sbin/ip and our programs have names that are no applet. The guest
# clock is not the host's: measure times inside the guest only.
# Exit status: the guest script's (GUEST_RC=N on the console), 77 when a
# prerequisite is missing, 124 on timeout, 125 if the guest never reported.
set -euo pipefail

skip() { echo "SKIP: $* - the SocketCAN tests need it (scripts/packages.txt)" >&2; exit 77; }

KERNEL="" MEM=512 SMP=2 TIMEOUT=300 SHARE="" KEEP=0 QUIET=0 SCRIPT=""
BINS=() FILES=() ENVS=() EXTRA_MODS=() QEXTRA=()
while getopts "g:b:f:e:9:m:s:t:k:M:KqQ:h" o; do
  case $o in
    g) SCRIPT=$OPTARG;; b) BINS+=("$OPTARG");; f) FILES+=("$OPTARG");; e) ENVS+=("$OPTARG");;
    9) SHARE=$(cd "$OPTARG" && pwd);; m) MEM=$OPTARG;; s) SMP=$OPTARG;; t) TIMEOUT=$OPTARG;;
    k) KERNEL=$OPTARG;; M) EXTRA_MODS+=("$OPTARG");; K) KEEP=1;; q) QUIET=1;;
    Q) read -r -a q <<< "$OPTARG"; QEXTRA+=("${q[@]}");;
    *) sed -n '2,32p' "$0"; exit 2;;
  esac
done
shift $((OPTIND - 1))
[ "${1:-}" = "--" ] && shift
GUEST_CMDS="$*"
[ -n "$SCRIPT" ] || [ -n "$GUEST_CMDS" ] || { echo "qemu-run.sh: give -g SCRIPT or -- COMMANDS" >&2; exit 2; }

# ---- prerequisites (missing -> SKIP)
command -v qemu-system-x86_64 >/dev/null || skip "qemu-system-x86_64 not installed (qemu-system-x86)"
if [ -z "$KERNEL" ]; then
  KERNEL=$(ls /boot/vmlinuz-* 2>/dev/null | sort -V | tail -1 || true)
fi
[ -n "$KERNEL" ] && [ -r "$KERNEL" ] || skip "no readable kernel image in /boot (linux-image-amd64)"
KV=${KERNEL##*/vmlinuz-}
MODDIR=/lib/modules/$KV
[ -d "$MODDIR" ] || skip "no $MODDIR for kernel $KV (linux-image-amd64)"
for t in cpio gzip modprobe; do command -v $t >/dev/null || skip "$t not installed"; done
BUSYBOX=$(command -v busybox || true)
[ -x /bin/busybox ] && BUSYBOX=/bin/busybox
[ -n "$BUSYBOX" ] && ! ldd "$BUSYBOX" >/dev/null 2>&1 || skip "no static busybox (busybox-static)"
modprobe -S "$KV" --show-depends vcan >/dev/null 2>&1 || skip "kernel $KV has no vcan module"

WORK=$(mktemp -d "${TMPDIR:-/tmp}/pamcanqemu.XXXXXX")
cleanup() { if [ $KEEP = 1 ]; then echo "qemu-run.sh: build dir kept: $WORK" >&2; else rm -rf "$WORK"; fi; }
trap cleanup EXIT
R=$WORK/root
mkdir -p "$R"/{bin,sbin,usr/bin,usr/sbin,usr/local/bin,lib,lib64,etc,proc,sys,dev,tmp,run,mnt/host,root}
T0=$(date +%s.%N)
cp "$BUSYBOX" "$R/bin/busybox"

add_binary() { # host path, guest path; a dynamic binary brings its libraries and loader
  local src=$1 dst=$2
  [ -e "$src" ] || { echo "qemu-run.sh: no such binary $src" >&2; exit 2; }
  mkdir -p "$R$(dirname "$dst")"
  cp -L "$src" "$R$dst"
  if ldd "$src" >/dev/null 2>&1; then
    ldd "$src" | grep -oE '/[^ ]+' | while read -r lib; do
      [ -e "$R$lib" ] || { mkdir -p "$R$(dirname "$lib")"; cp -L "$lib" "$R$lib"; }
      # a library of the build tree (libpamhil-client) is found through the
      # binary's $ORIGIN-relative RUNPATH, which does not hold at its guest
      # path: put it on the guest loader's default path as well
      case $lib in
      /lib/* | /lib64/* | /usr/lib/* | /usr/lib64/*) ;;
      *) mkdir -p "$R/lib/x86_64-linux-gnu"
         [ -e "$R/lib/x86_64-linux-gnu/${lib##*/}" ] || cp -L "$lib" "$R/lib/x86_64-linux-gnu/${lib##*/}" ;;
      esac
    done
  fi
}

# ---- kernel modules, resolved on the host from modules.dep, loaded in order
MODS=(can can_raw can_bcm can_gw vcan vxcan "${EXTRA_MODS[@]}")
[ -n "$SHARE" ] && MODS+=(virtio_pci 9pnet_virtio 9p)
: > "$R/modules.order"
for m in "${MODS[@]}"; do
  modprobe -S "$KV" --show-depends "$m" 2>/dev/null | awk '$1=="insmod"{print $2}' | while read -r ko; do
    rel=${ko#"$MODDIR/"}
    case $rel in *.xz) out=${rel%.xz};; *.zst) out=${rel%.zst};; *) out=$rel;; esac
    grep -qxF "$out" "$R/modules.order" && continue
    mkdir -p "$R$MODDIR/$(dirname "$rel")"
    case $ko in
      *.xz) xz -dc "$ko" > "$R$MODDIR/$out";;
      *.zst) zstd -dcq "$ko" > "$R$MODDIR/$out";;
      *) cp "$ko" "$R$MODDIR/$out";;
    esac
    echo "$out" >> "$R/modules.order"
  done
done

# ---- tools and the caller's binaries and files
for u in candump cansend cangen canbusload; do
  [ -x /usr/bin/$u ] && add_binary /usr/bin/$u /usr/bin/$u
done
[ -x /sbin/ip ] && add_binary /sbin/ip /usr/sbin/ip
for b in "${BINS[@]}"; do
  src=${b%%:*} dst=${b#*:}
  [ "$dst" = "$b" ] && dst=/usr/local/bin/$(basename "$src")
  add_binary "$src" "$dst"
done
for f in "${FILES[@]}"; do
  src=${f%%:*} dst=${f#*:}
  [ "$dst" != "$f" ] || { echo "qemu-run.sh: -f needs PATH:GUESTPATH ($f)" >&2; exit 2; }
  mkdir -p "$R$(dirname "$dst")"
  cp -a "$src" "$R$dst"
done
if [ -n "$SCRIPT" ]; then cp "$SCRIPT" "$R/guest.sh"; else printf '%s\n' "$GUEST_CMDS" > "$R/guest.sh"; fi
: > "$R/guest.env"
for e in "${ENVS[@]}"; do printf 'export %q\n' "$e" >> "$R/guest.env"; done

cat > "$R/init" <<EOF
#!/bin/busybox sh
/bin/busybox --install -s
export PATH=/usr/local/bin:/usr/bin:/usr/sbin:/bin:/sbin HOME=/root
mount -t proc proc /proc; mount -t sysfs sys /sys; mount -t devtmpfs dev /dev
mkdir -p /dev/pts /dev/shm; mount -t tmpfs tmp /tmp; mount -t tmpfs shm /dev/shm
for m in \$(cat /modules.order); do insmod $MODDIR/\$m || echo "insmod \$m FAILED"; done
ip link set lo up
ip link add dev vcan0 type vcan && ip link set vcan0 up
ip link add dev vcan1 type vcan && ip link set vcan1 mtu 72 && ip link set vcan1 up
if grep -q 9p /proc/filesystems; then mount -t 9p -o trans=virtio,version=9p2000.L,msize=262144 host0 /mnt/host && echo "9p: host dir at /mnt/host"; fi
. /guest.env
echo "=== GUEST START uptime \$(cut -d' ' -f1 /proc/uptime) s"
cd /root; sh /guest.sh; rc=\$?
echo "=== GUEST END uptime \$(cut -d' ' -f1 /proc/uptime) s"
echo "GUEST_RC=\$rc"
sync; poweroff -f
EOF
chmod +x "$R/init"
(cd "$R" && find . | cpio -o -H newc --quiet) | gzip -1 > "$WORK/initrd.gz"
T1=$(date +%s.%N)

ACCEL=(-accel tcg,thread=multi -cpu max)
if [ -w /dev/kvm ] && [ -r /dev/kvm ]; then ACCEL=(-accel kvm -cpu host); fi
QARGS=(-kernel "$KERNEL" -initrd "$WORK/initrd.gz" -append 'console=ttyS0 quiet panic=-1'
       -nographic -no-reboot -m "$MEM" -smp "$SMP" "${ACCEL[@]}")
QARGS+=("${QEXTRA[@]}")
printf '%s\n' "${QEXTRA[@]}" | grep -qE '^-(nic|netdev|net)$' || QARGS+=(-nic none)
[ -n "$SHARE" ] && QARGS+=(-virtfs "local,path=$SHARE,mount_tag=host0,security_model=none")
set +e
if [ $QUIET = 1 ]; then
  timeout "$TIMEOUT" qemu-system-x86_64 "${QARGS[@]}" < /dev/null > "$WORK/console.log" 2>&1
  qrc=$?
else
  timeout "$TIMEOUT" qemu-system-x86_64 "${QARGS[@]}" < /dev/null 2>&1 | tee "$WORK/console.log"
  qrc=${PIPESTATUS[0]}
fi
set -e
T2=$(date +%s.%N)
grc=$(tr -d '\r' < "$WORK/console.log" | sed -n 's/^GUEST_RC=\([0-9]*\).*/\1/p' | tail -1)
printf 'qemu-run.sh: initramfs %s built in %.1f s, qemu wall %.1f s (%s), qemu rc %s, guest rc %s\n' \
  "$(du -h "$WORK/initrd.gz" | cut -f1)" "$(awk "BEGIN{print $T1-$T0}")" "$(awk "BEGIN{print $T2-$T1}")" \
  "${ACCEL[1]%%,*}" "$qrc" "${grc:-none}" >&2
# the guest's speed follows the host's: say what the host was
printf 'qemu-run.sh: host %s, %s cpus, load %s\n' \
  "$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -1)" "$(nproc)" \
  "$(cut -d' ' -f1-3 /proc/loadavg)" >&2
[ "$qrc" = 124 ] && { echo "qemu-run.sh: timeout after $TIMEOUT s" >&2; exit 124; }
[ -n "$grc" ] && exit "$grc"
exit 125
