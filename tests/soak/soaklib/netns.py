"""netns.py - the network fault: server and controller in two network
namespaces, with packet loss made by nftables in the controller's."""
import os
import re
import shutil
import subprocess


def run_quiet(cmd, check=True):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if check and r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: {r.stderr.strip() or r.returncode}")
    return r


class Netns:
    """Two network namespaces (server, controller) joined by a veth pair, each
    with a Cyclone config pinned to its end (no multicast, peers = both
    addresses), and packet loss by nftables inside the controller's."""

    def __init__(self, workdir):
        tag = os.getpid()
        self.srv, self.ctl = f"pamhil-srv-{tag}", f"pamhil-ctl-{tag}"
        self.if_srv, self.if_ctl = f"pshv{tag % 100000}", f"pchv{tag % 100000}"
        sub = 16 + tag % 200
        self.ip_srv, self.ip_ctl = f"10.213.{sub}.1", f"10.213.{sub}.2"
        self.xml_srv = os.path.join(workdir, "cyclonedds-srv.xml")
        self.xml_ctl = os.path.join(workdir, "cyclonedds-ctl.xml")
        self.up = False
        self.loss = 0
        self.drops_total = 0

    @staticmethod
    def available():
        if os.geteuid() != 0:
            return "not root: network namespaces need CAP_SYS_ADMIN"
        if shutil.which("ip") is None or shutil.which("nft") is None:
            return "ip (iproute2) or nft (nftables) not installed"
        r = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True)
        if r.returncode != 0:
            return "ip netns unavailable: " + r.stderr.strip()
        probe = f"pamhil-probe-{os.getpid()}"  # listing may work where creating does not (a container)
        r = subprocess.run(["ip", "netns", "add", probe], capture_output=True, text=True)
        if r.returncode != 0:
            return "cannot create a network namespace: " + r.stderr.strip()
        # entering it remounts / as a slave, which fails where / is not a
        # mount point (a chroot): then nothing can run inside a namespace
        r = subprocess.run(["ip", "-n", probe, "link", "set", "lo", "up"], capture_output=True, text=True)
        subprocess.run(["ip", "netns", "del", probe], capture_output=True)
        if r.returncode != 0:
            return "cannot enter a network namespace (ip -n): " + r.stderr.strip()
        return None

    @staticmethod
    def remove_stale():
        """namespaces of earlier runs whose pamhil-soak died without cleaning up"""
        r = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True)
        for line in r.stdout.splitlines():
            m = re.match(r"(pamhil-(?:srv|ctl)-(\d+))", line)
            if m and not os.path.exists(f"/proc/{m.group(2)}"):
                subprocess.run(["ip", "netns", "del", m.group(1)], capture_output=True)

    def xml(self, iface, peers):
        p = "".join(f'<Peer address="{a}"/>' for a in peers)
        return ('<?xml version="1.0" encoding="UTF-8" ?>\n'
                '<CycloneDDS xmlns="https://cdds.io/config"><Domain Id="any">\n'
                f'  <General><Interfaces><NetworkInterface name="{iface}"/></Interfaces>\n'
                '    <AllowMulticast>false</AllowMulticast></General>\n'
                '  <Discovery><ParticipantIndex>auto</ParticipantIndex>'
                '<MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>\n'
                f'    <Peers>{p}</Peers></Discovery>\n'
                '</Domain></CycloneDDS>\n')

    def create(self):
        self.remove_stale()
        steps = [["ip", "netns", "add", self.srv], ["ip", "netns", "add", self.ctl]]
        self.up = True  # from here on, delete() cleans up whatever exists
        for s in steps:
            run_quiet(s)
        for s in (["ip", "link", "add", self.if_srv, "netns", self.srv, "type", "veth", "peer", "name",
                   self.if_ctl, "netns", self.ctl],
                  ["ip", "-n", self.srv, "addr", "add", self.ip_srv + "/24", "dev", self.if_srv],
                  ["ip", "-n", self.ctl, "addr", "add", self.ip_ctl + "/24", "dev", self.if_ctl],
                  ["ip", "-n", self.srv, "link", "set", self.if_srv, "up"],
                  ["ip", "-n", self.ctl, "link", "set", self.if_ctl, "up"],
                  ["ip", "-n", self.srv, "link", "set", "lo", "up"],
                  ["ip", "-n", self.ctl, "link", "set", "lo", "up"]):
            run_quiet(s)
        peers = [self.ip_srv, self.ip_ctl]
        with open(self.xml_srv, "w") as f:
            f.write(self.xml(self.if_srv, peers))
        with open(self.xml_ctl, "w") as f:
            f.write(self.xml(self.if_ctl, peers))
        self.set_loss(0)

    def set_loss(self, pct):
        """drop pct % of the UDP packets in and out of the controller's namespace"""
        rules = ""
        if pct > 0:
            match = "meta l4proto udp" + (f" numgen random mod 100 < {pct}" if pct < 100 else "")
            rules = (f"  chain in {{ type filter hook input priority 0; policy accept;\n"
                     f"    {match} counter drop; }}\n"
                     f"  chain out {{ type filter hook output priority 0; policy accept;\n"
                     f"    {match} counter drop; }}\n")
        self.drops_total += self.dropped()
        script = ("table inet pamhil_loss\ndelete table inet pamhil_loss\n"
                  f"table inet pamhil_loss {{\n{rules}}}\n")
        r = subprocess.run(["ip", "netns", "exec", self.ctl, "nft", "-f", "-"], input=script,
                           capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError("nft: " + r.stderr.strip())
        self.loss = pct

    def dropped(self):
        r = subprocess.run(["ip", "netns", "exec", self.ctl, "nft", "list", "table", "inet", "pamhil_loss"],
                           capture_output=True, text=True)
        return sum(int(x) for x in re.findall(r"counter packets (\d+)", r.stdout))

    def delete(self):
        if not self.up:
            return
        for ns in (self.ctl, self.srv):  # the veth pair goes with them
            subprocess.run(["ip", "netns", "del", ns], capture_output=True)
        self.up = False


