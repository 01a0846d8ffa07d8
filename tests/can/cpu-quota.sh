#!/bin/bash
# cpu-quota.sh PCT CMD... - run CMD (and all it starts) with PCT % of the
# machine's CPUs, by a CFS quota on a cgroup of its own: a slower machine
# for the qemu tests, e.g.
#   tests/can/cpu-quota.sh 40 meson test -C build --suite can
# (40 % of 2 cores: as if they ran at 0.8 of one). The CFS period is short
# (CPU_QUOTA_PERIOD_US, default 2500 us), so that the quota slows the work
# down finely instead of stopping it for tens of ms at a time.
# Needs root; cgroup v2 (cpu.max) or the v1 cpu controller (cfs_quota_us).
# Prints the cgroup's cpu.stat (throttled periods and time) at the end and
# exits with CMD's status.
set -euo pipefail
[ $# -ge 2 ] || { sed -n '2,11p' "$0"; exit 2; }
pct=$1; shift
case $pct in ''|*[!0-9]*) echo "cpu-quota.sh: PCT must be a whole number, got '$pct'" >&2; exit 2;; esac
[ "$pct" -ge 1 ] && [ "$pct" -le 100 ] || { echo "cpu-quota.sh: PCT must be in 1..100, got $pct" >&2; exit 2; }
ncpu=$(nproc)
period=${CPU_QUOTA_PERIOD_US:-2500}
# the kernel's minimum quota is 1 ms: lengthen the period if need be
min_period=$(( (100000 + pct * ncpu - 1) / (pct * ncpu) ))
[ "$period" -ge "$min_period" ] || period=$min_period
quota=$(( period * ncpu * pct / 100 ))

if [ -f /sys/fs/cgroup/cgroup.controllers ]; then # cgroup v2 only
  root=/sys/fs/cgroup
  grep -qw cpu $root/cgroup.subtree_control || echo +cpu > $root/cgroup.subtree_control
  grp=$root/pamhil-quota.$$
  mkdir "$grp"
  echo "$quota $period" > "$grp/cpu.max"
elif [ -d /sys/fs/cgroup/cpu ] && [ -f /sys/fs/cgroup/cpu/cpu.cfs_quota_us ]; then
  root=/sys/fs/cgroup/cpu
  grp=$root/pamhil-quota.$$
  mkdir "$grp"
  echo "$period" > "$grp/cpu.cfs_period_us"
  echo "$quota" > "$grp/cpu.cfs_quota_us"
else
  echo "cpu-quota.sh: no cgroup cpu controller found (v2 cpu.max or v1 cpu)" >&2; exit 2
fi
cleanup() {
  echo $$ > "$root/cgroup.procs" 2>/dev/null || true
  echo "cpu-quota.sh: $pct % of $ncpu cpus ($quota us per $period us): $(tr '\n' ' ' < "$grp/cpu.stat")" >&2
  rmdir "$grp" 2>/dev/null || echo "cpu-quota.sh: $grp still has processes, left in place" >&2
}
trap cleanup EXIT
echo $$ > "$grp/cgroup.procs"
set +e
"$@"
