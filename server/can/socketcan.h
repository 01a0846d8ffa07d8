/* socketcan.h - non-blocking SocketCAN raw sockets for the rig: open with
 * id filters and an error-frame mask (CAN_RAW_ERR_FILTER), optional CAN FD
 * (CAN_RAW_FD_FRAMES), receive in batches with recvmmsg(MSG_DONTWAIT), send
 * with MSG_DONTWAIT (a full queue is a counted drop, never a wait).
 * RT-SAFE after pam_can_open(): recv/send allocate nothing and never block;
 * the receive buffers live inside struct pam_can_socket.
 */
#ifndef PAM_SOCKETCAN_H
#define PAM_SOCKETCAN_H

#include <stdbool.h>
#include <stdint.h>
#include <sys/socket.h>
#include <linux/can.h>
#include <linux/can/error.h>

#ifdef __cplusplus
extern "C" {
#endif

#ifndef CANFD_FDF
#define CANFD_FDF 0x04 /* newer uapi headers define it; set on FD frames by recv */
#endif

#define PAM_CAN_RX_BATCH 32 /* frames per recvmmsg call */
#define PAM_CAN_FILTER_MAX 16

/* Error classes the rig subscribes to (CAN_RAW_ERR_FILTER). */
#define PAM_CAN_ERR_MASK_DEFAULT                                                         \
	(CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_PROT | CAN_ERR_TRX | CAN_ERR_ACK |   \
	 CAN_ERR_BUSOFF | CAN_ERR_BUSERROR | CAN_ERR_RESTARTED)

struct pam_can_socket_stats {
	uint64_t rx_frames;      /* data and error frames returned */
	uint64_t rx_fd_frames;   /* ... of them CAN FD */
	uint64_t rx_calls;       /* recvmmsg calls that returned frames */
	uint64_t rx_queue_drops; /* frames the kernel dropped: receive queue full (SO_RXQ_OVFL) */
	uint64_t rx_link_down;   /* ENETDOWN reported on receive */
	uint64_t rx_errors;      /* other receive errors */
	uint64_t tx_frames;
	uint64_t tx_drops;       /* EAGAIN / ENOBUFS: queue full, frame dropped */
	uint64_t tx_link_down;   /* ENETDOWN on send */
	uint64_t tx_errors;      /* other send errors */
};

struct pam_can_socket {
	int fd;
	bool fd_frames;            /* the socket accepts CAN FD */
	uint32_t rxq_ovfl_seen;    /* the kernel's cumulative drop count, last seen */
	struct pam_can_socket_stats st;
	struct canfd_frame rx[PAM_CAN_RX_BATCH];
	struct mmsghdr msgs[PAM_CAN_RX_BATCH];
	struct iovec iov[PAM_CAN_RX_BATCH];
	char ctl[PAM_CAN_RX_BATCH][64];
};

struct pam_can_open_opts {
	const char *iface;
	bool fd_frames;                     /* CAN_RAW_FD_FRAMES */
	canid_t ids[PAM_CAN_FILTER_MAX];    /* exact 11-bit ids to pass; n_ids 0 = all */
	unsigned n_ids;
	can_err_mask_t err_mask;            /* 0 = no error frames */
	int rcvbuf_bytes;                   /* 0 = kernel default */
};

/* Not RT: socket, options, bind. 0, or -1 with the failing step and errno
 * text in msg (e.g. "socket(PF_CAN): Address family not supported"). */
int pam_can_open(struct pam_can_socket *s, const struct pam_can_open_opts *o, char *msg,
		 size_t msglen);
void pam_can_close(struct pam_can_socket *s);

/* RT-SAFE. One recvmmsg(MSG_DONTWAIT) into s->rx. Returns the number of
 * frames (0 when nothing is pending), -ENETDOWN once when the interface went
 * down (call again: later frames are still there), or another -errno.
 * FD frames have CANFD_FDF set in flags. */
int pam_can_recv_batch(struct pam_can_socket *s);
/* RT-SAFE. Send one frame without blocking; as_fd sends a CAN FD frame (the
 * socket must be FD-enabled), else a classic one (len <= 8). Returns 0 sent,
 * 1 dropped (EAGAIN/ENOBUFS, counted), -ENETDOWN, or another -errno. */
int pam_can_send(struct pam_can_socket *s, const struct canfd_frame *f, bool as_fd);

/* Error frames (CAN_ERR_FLAG in can_id) decoded; pure. */
struct pam_can_error_info {
	bool bus_off, restarted;       /* CAN_ERR_BUSOFF, CAN_ERR_RESTARTED */
	bool passive, warning, active; /* controller: error passive, warning, back to active */
	bool rx_overflow, tx_overflow;
	bool bus_error, protocol, ack, tx_timeout, lost_arbitration, transceiver;
	bool have_counters;            /* CAN_ERR_CNT: tec/rec valid */
	uint8_t tec, rec;
};
/* 0 and *e filled for an error frame; -1 if f is no error frame. */
int pam_can_parse_error_frame(const struct canfd_frame *f, struct pam_can_error_info *e);

/* Not RT: set an interface administratively up or down (SIOCSIFFLAGS,
 * needs CAP_NET_ADMIN). pamrig-emu's link-down fault. 0 or -1 with msg. */
int pam_can_link_set(const char *iface, bool up, char *msg, size_t msglen);

#ifdef __cplusplus
}
#endif
#endif /* PAM_SOCKETCAN_H */
