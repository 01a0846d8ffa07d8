/* socketcan.c - non-blocking SocketCAN raw socket I/O (see socketcan.h).
 * RT-SAFE after pam_can_open(): pam_can_recv_batch() and pam_can_send() make
 * only non-blocking syscalls on buffers inside struct pam_can_socket.
 */
#include "socketcan.h"

#include <errno.h>
#include <net/if.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <unistd.h>
#include <linux/can/raw.h>

static int fail(char *msg, size_t msglen, const char *what, const char *iface)
{
	int e = errno;
	snprintf(msg, msglen, "%s on %s: %s", what, iface, strerror(e));
	return -1;
}

static int check_opts(const struct pam_can_open_opts *o, char *msg, size_t msglen)
{
	if (!o->iface || !o->iface[0] || strlen(o->iface) >= IFNAMSIZ) {
		snprintf(msg, msglen, "CAN interface name \"%s\": must be 1..%d characters",
			 o->iface ? o->iface : "", IFNAMSIZ - 1);
		return -1;
	}
	if (o->n_ids > PAM_CAN_FILTER_MAX) {
		snprintf(msg, msglen, "CAN filter: %u ids, at most %d", o->n_ids, PAM_CAN_FILTER_MAX);
		return -1;
	}
	return 0;
}

static int set_filters(int fd, const struct pam_can_open_opts *o, char *msg, size_t msglen)
{
	struct can_filter flt[PAM_CAN_FILTER_MAX];
	for (unsigned i = 0; i < o->n_ids; i++) {
		/* 11-bit ids only; remote frames pass so that they are counted as rejects */
		flt[i].can_id = o->ids[i] & CAN_SFF_MASK;
		flt[i].can_mask = CAN_EFF_FLAG | CAN_SFF_MASK;
	}
	if (o->n_ids &&
	    setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, flt, (socklen_t)(o->n_ids * sizeof flt[0])))
		return fail(msg, msglen, "setsockopt(CAN_RAW_FILTER)", o->iface);
	can_err_mask_t em = o->err_mask;
	if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &em, sizeof em))
		return fail(msg, msglen, "setsockopt(CAN_RAW_ERR_FILTER)", o->iface);
	return 0;
}

static int set_socket_options(int fd, const struct pam_can_open_opts *o, char *msg,
			      size_t msglen)
{
	int on = 1;
	if (o->fd_frames && setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on))
		return fail(msg, msglen, "setsockopt(CAN_RAW_FD_FRAMES)", o->iface);
	/* the kernel reports its cumulative receive-queue drop count per message */
	if (setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on))
		return fail(msg, msglen, "setsockopt(SO_RXQ_OVFL)", o->iface);
	/* beyond net.core.rmem_max needs CAP_NET_ADMIN (SO_RCVBUFFORCE) */
	if (o->rcvbuf_bytes > 0 &&
	    setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &o->rcvbuf_bytes, sizeof o->rcvbuf_bytes) &&
	    setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &o->rcvbuf_bytes, sizeof o->rcvbuf_bytes))
		return fail(msg, msglen, "setsockopt(SO_RCVBUF)", o->iface);
	return 0;
}

static int bind_iface(int fd, const char *iface, char *msg, size_t msglen)
{
	struct sockaddr_can addr = { .can_family = AF_CAN };
	addr.can_ifindex = (int)if_nametoindex(iface);
	if (addr.can_ifindex == 0)
		return fail(msg, msglen, "if_nametoindex", iface);
	if (bind(fd, (struct sockaddr *)&addr, sizeof addr))
		return fail(msg, msglen, "bind", iface);
	return 0;
}

/* the mmsghdr array is set up once; recv only resets lengths */
static void setup_rx_batch(struct pam_can_socket *s)
{
	for (int i = 0; i < PAM_CAN_RX_BATCH; i++) {
		s->iov[i].iov_base = &s->rx[i];
		s->iov[i].iov_len = sizeof s->rx[i];
		s->msgs[i].msg_hdr.msg_iov = &s->iov[i];
		s->msgs[i].msg_hdr.msg_iovlen = 1;
		s->msgs[i].msg_hdr.msg_control = s->ctl[i];
		s->msgs[i].msg_hdr.msg_controllen = sizeof s->ctl[i];
	}
}

int pam_can_open(struct pam_can_socket *s, const struct pam_can_open_opts *o, char *msg,
		 size_t msglen)
{
	memset(s, 0, sizeof *s);
	s->fd = -1;
	if (check_opts(o, msg, msglen))
		return -1;
	int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
	if (fd < 0)
		return fail(msg, msglen, "socket(PF_CAN, SOCK_RAW, CAN_RAW)", o->iface);
	if (set_filters(fd, o, msg, msglen) || set_socket_options(fd, o, msg, msglen) ||
	    bind_iface(fd, o->iface, msg, msglen)) {
		close(fd);
		return -1;
	}
	s->fd = fd;
	s->fd_frames = o->fd_frames;
	setup_rx_batch(s);
	return 0;
}

void pam_can_close(struct pam_can_socket *s)
{
	if (s->fd >= 0)
		close(s->fd);
	s->fd = -1;
}

int pam_can_recv_batch(struct pam_can_socket *s)
{
	for (int i = 0; i < PAM_CAN_RX_BATCH; i++) {
		s->msgs[i].msg_hdr.msg_controllen = sizeof s->ctl[i];
		s->msgs[i].msg_hdr.msg_flags = 0;
		s->msgs[i].msg_len = 0;
	}
	int n = recvmmsg(s->fd, s->msgs, PAM_CAN_RX_BATCH, MSG_DONTWAIT, NULL);
	if (n < 0) {
		int e = errno;
		if (e == EAGAIN || e == EWOULDBLOCK || e == EINTR)
			return 0;
		if (e == ENETDOWN) {
			s->st.rx_link_down++;
			return -ENETDOWN;
		}
		s->st.rx_errors++;
		return -e;
	}
	int out = 0;
	for (int i = 0; i < n; i++) {
		struct msghdr *h = &s->msgs[i].msg_hdr;
		for (struct cmsghdr *c = CMSG_FIRSTHDR(h); c; c = CMSG_NXTHDR(h, c))
			if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
				uint32_t total;
				memcpy(&total, CMSG_DATA(c), sizeof total);
				s->st.rx_queue_drops += (uint32_t)(total - s->rxq_ovfl_seen);
				s->rxq_ovfl_seen = total;
			}
		struct canfd_frame *f = &s->rx[i];
		if (s->msgs[i].msg_len == CANFD_MTU) {
			f->flags |= CANFD_FDF;
			s->st.rx_fd_frames++;
		} else if (s->msgs[i].msg_len == CAN_MTU) {
			f->flags = 0; /* __pad of struct can_frame */
		} else {
			s->st.rx_errors++; /* CAN XL or truncated: not ours */
			continue;
		}
		if (out != i)
			s->rx[out] = *f;
		out++;
	}
	s->st.rx_frames += (uint64_t)out;
	s->st.rx_calls++;
	return out;
}

int pam_can_send(struct pam_can_socket *s, const struct canfd_frame *f, bool as_fd)
{
	size_t mtu = CAN_MTU;
	struct canfd_frame tmp;
	if (as_fd) {
		if (!s->fd_frames)
			return -EINVAL;
		mtu = CANFD_MTU;
	} else if (f->len > CAN_MAX_DLEN) {
		return -EMSGSIZE;
	}
	tmp = *f;
	/* FD frames switch to the data bit rate for the payload */
	tmp.flags = as_fd ? (uint8_t)((f->flags & ~CANFD_FDF) | CANFD_BRS) : 0;
	ssize_t n = send(s->fd, &tmp, mtu, MSG_DONTWAIT);
	if (n == (ssize_t)mtu) {
		s->st.tx_frames++;
		return 0;
	}
	int e = n < 0 ? errno : EIO;
	if (e == EAGAIN || e == EWOULDBLOCK || e == ENOBUFS) {
		s->st.tx_drops++;
		return 1;
	}
	if (e == ENETDOWN) {
		s->st.tx_link_down++;
		return -ENETDOWN;
	}
	s->st.tx_errors++;
	return -e;
}

int pam_can_parse_error_frame(const struct canfd_frame *f, struct pam_can_error_info *e)
{
	if (!(f->can_id & CAN_ERR_FLAG))
		return -1;
	canid_t c = f->can_id & CAN_ERR_MASK;
	const uint8_t *d = f->data;
	memset(e, 0, sizeof *e);
	e->bus_off = c & CAN_ERR_BUSOFF;
	e->restarted = c & CAN_ERR_RESTARTED;
	e->bus_error = c & CAN_ERR_BUSERROR;
	e->protocol = c & CAN_ERR_PROT;
	e->ack = c & CAN_ERR_ACK;
	e->tx_timeout = c & CAN_ERR_TX_TIMEOUT;
	e->lost_arbitration = c & CAN_ERR_LOSTARB;
	e->transceiver = c & CAN_ERR_TRX;
	if (c & CAN_ERR_CRTL) {
		e->passive = d[1] & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE);
		e->warning = d[1] & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING);
		e->active = d[1] & CAN_ERR_CRTL_ACTIVE;
		e->rx_overflow = d[1] & CAN_ERR_CRTL_RX_OVERFLOW;
		e->tx_overflow = d[1] & CAN_ERR_CRTL_TX_OVERFLOW;
	}
	if (c & CAN_ERR_CNT) {
		e->have_counters = true;
		e->tec = d[6];
		e->rec = d[7];
	}
	return 0;
}

int pam_can_link_set(const char *iface, bool up, char *msg, size_t msglen)
{
	struct ifreq ifr;
	if (!iface || strlen(iface) >= IFNAMSIZ) {
		snprintf(msg, msglen, "interface name \"%s\": too long", iface ? iface : "");
		return -1;
	}
	int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
	if (fd < 0)
		return fail(msg, msglen, "socket(AF_UNIX) for SIOCSIFFLAGS", iface);
	memset(&ifr, 0, sizeof ifr);
	snprintf(ifr.ifr_name, sizeof ifr.ifr_name, "%s", iface);
	if (ioctl(fd, SIOCGIFFLAGS, &ifr) < 0)
		goto out_close_fd_err_get;
	if (up)
		ifr.ifr_flags |= IFF_UP;
	else
		ifr.ifr_flags &= ~IFF_UP;
	if (ioctl(fd, SIOCSIFFLAGS, &ifr) < 0)
		goto out_close_fd_err_set;
	close(fd);
	return 0;

out_close_fd_err_get:
	fail(msg, msglen, "ioctl(SIOCGIFFLAGS)", iface);
	goto out_close_fd;
out_close_fd_err_set:
	fail(msg, msglen, "ioctl(SIOCSIFFLAGS)", iface);
out_close_fd:
	close(fd);
	return -1;
}
