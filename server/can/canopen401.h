/* canopen401.h - encode and decode the CANopen frames of the pamhil rig: one
 * CiA 401 (generic I/O) node in the CiA 301 predefined connection set.
 * RT-SAFE: pure functions on caller-owned frames; no I/O, no allocation,
 * no clock. docs/can.md shows every frame with byte vectors that the unit
 * tests (tests/can/test_canframe.c) check.
 *
 *   NMT        0x000      master -> node   [command, node id]
 *   SYNC       0x080      master -> node   [] or [counter 1..overflow]
 *   EMCY       0x080+n    node -> master   [code lo, code hi, register, 5 x vendor]
 *   TPDO1      0x180+n    node -> master   digital inputs, di_bytes bytes
 *   RPDO1      0x200+n    master -> node   digital outputs (valves, damper), do_bytes
 *   TPDO2      0x280+n    node -> master   analog inputs, int16 LE per channel
 *   RPDO2      0x300+n    master -> node   analog outputs, int16 LE per channel
 *   heartbeat  0x700+n    node -> master   [NMT state]
 *
 * Frames use the Linux struct canfd_frame (a classic frame is its first 16
 * bytes); the codec never looks at bytes past len. Decoders return 0 or a
 * negated enum pam_co_reject, and leave their outputs untouched on reject.
 */
#ifndef PAM_CANOPEN401_H
#define PAM_CANOPEN401_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <linux/can.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---- CiA 301 constants ---- */
#define PAM_CO_ID_NMT 0x000u
#define PAM_CO_ID_SYNC 0x080u
#define PAM_CO_FC_EMCY 0x080u
#define PAM_CO_FC_TPDO1 0x180u
#define PAM_CO_FC_RPDO1 0x200u
#define PAM_CO_FC_TPDO2 0x280u
#define PAM_CO_FC_RPDO2 0x300u
#define PAM_CO_FC_HEARTBEAT 0x700u
#define PAM_CO_NODE_MIN 1
#define PAM_CO_NODE_MAX 127
#define PAM_CO_SYNC_COUNTER_MAX 240 /* highest legal sync counter overflow value */
#define PAM_CO_EMCY_LEN 8
#define PAM_CO_DIGITAL_BYTES_MAX 8 /* CiA 401: up to 64 digital I/O in PDO1 */
#define PAM_CO_ANALOG_CHANNELS_MAX 4 /* int16 channels in one classic PDO */

enum pam_co_nmt_command {
	PAM_CO_NMT_START = 0x01,       /* start remote node -> operational */
	PAM_CO_NMT_STOP = 0x02,        /* stop remote node -> stopped */
	PAM_CO_NMT_PREOP = 0x80,       /* enter pre-operational */
	PAM_CO_NMT_RESET_NODE = 0x81,  /* reset application (then boot-up) */
	PAM_CO_NMT_RESET_COMM = 0x82,  /* reset communication (then boot-up) */
};

/* The heartbeat byte (bit 7, the node-guarding toggle, is always 0 here). */
enum pam_co_nmt_state {
	PAM_CO_STATE_BOOTUP = 0x00,
	PAM_CO_STATE_STOPPED = 0x04,
	PAM_CO_STATE_OPERATIONAL = 0x05,
	PAM_CO_STATE_PREOP = 0x7F,
	PAM_CO_STATE_UNKNOWN = 0xFF, /* no heartbeat yet (never on the bus) */
};

/* Why a frame was rejected; counted per reason by the master and the node. */
enum pam_co_reject {
	PAM_CO_OK = 0,
	PAM_CO_REJECT_UNKNOWN_ID = 1, /* not an id of this node's connection set */
	PAM_CO_REJECT_FORMAT = 2,     /* extended id, remote request or error flag */
	PAM_CO_REJECT_LENGTH = 3,     /* data length differs from the mapping */
	PAM_CO_REJECT_RANGE = 4,      /* analog value outside its calibrated span */
	PAM_CO_REJECT_VALUE = 5,      /* bad NMT command/state, contradictory outputs */
	PAM_CO_REJECT_COUNT = 6,
};

/* "ok", "unknown_id", "format", "length", "range", "value". */
const char *pam_co_reject_name(int reason);
/* "boot-up", "stopped", "operational", "pre-operational", "unknown". */
const char *pam_co_state_name(int state);

/* Valve modes carried by RPDO1: the same numbers as VALVE_* in
 * idl/pamhil.idl and enum pam_valve_mode in plant/pam_plant.h. */
enum pam_co_valve {
	PAM_CO_VALVE_EXHAUST = 0,
	PAM_CO_VALVE_HOLD = 1,
	PAM_CO_VALVE_FILL = 2,
	PAM_CO_VALVE_PROPORTIONAL = 3,
};

/* Linear scaling of one int16 channel: raw_min <-> si_min, raw_max <-> si_max
 * (either may be the larger). The SI side is what the device measures or
 * takes (Pa in the sensor's reference, m of the sensor's quantity, u). */
struct pam_co_scale {
	int32_t raw_min, raw_max; /* within int16, distinct */
	double si_min, si_max;    /* finite, distinct */
};

/* The node's mapping: which bit and channel carries what. Bits count from
 * bit 0 of byte 0 (LSB first); -1 = not mapped. */
struct pam_co_map {
	uint8_t node_id;       /* 1..127 */
	uint8_t do_bytes;      /* RPDO1 length, 1..8 */
	uint8_t di_bytes;      /* TPDO1 length, 1..8 */
	uint8_t ao_channels;   /* RPDO2 int16 channels, 1..4 */
	uint8_t ai_channels;   /* TPDO2 int16 channels, 1..4 */
	int8_t bit_fill, bit_exhaust, bit_damper, bit_prop; /* digital outputs */
	int8_t in_bit_lower_stop, in_bit_upper_stop, in_bit_damper; /* inputs, -1 ok */
	uint8_t prop_channel, pressure_channel, position_channel;
	struct pam_co_scale prop;     /* si = u in [-1, 1] */
	struct pam_co_scale pressure; /* si = Pa (gauge or absolute: the sensor's) */
	struct pam_co_scale position; /* si = m (contraction or arm: the sensor's) */
};

/* What RPDO1 + RPDO2 carry. */
struct pam_co_outputs {
	int valve;   /* enum pam_co_valve */
	double u;    /* proportional set point [-1, 1] */
	bool damper; /* hydraulic damper engaged */
};

/* What TPDO1 + TPDO2 carry, in the sensors' own SI quantities. */
struct pam_co_inputs {
	uint64_t digital;    /* the raw TPDO1 bits */
	bool lower_stop, upper_stop, damper; /* mapped digital inputs (false if unmapped) */
	double pressure_Pa;  /* as the sensor reports (reference: config) */
	double position_m;   /* as the sensor reports (quantity: config) */
	int16_t raw[PAM_CO_ANALOG_CHANNELS_MAX];
};

struct pam_co_emcy {
	uint16_t code;      /* 0x0000: error reset / no error */
	uint8_t error_register;
	uint8_t vendor[5];
};

enum pam_co_kind {
	PAM_CO_KIND_UNKNOWN = 0,
	PAM_CO_KIND_NMT,
	PAM_CO_KIND_SYNC,
	PAM_CO_KIND_EMCY,
	PAM_CO_KIND_TPDO1,
	PAM_CO_KIND_RPDO1,
	PAM_CO_KIND_TPDO2,
	PAM_CO_KIND_RPDO2,
	PAM_CO_KIND_HEARTBEAT,
};

/* One decoded frame. Only the member of its kind is valid. */
struct pam_co_msg {
	enum pam_co_kind kind;
	union {
		struct { uint8_t command, node; } nmt;
		uint8_t sync_counter; /* 0: SYNC without counter */
		struct pam_co_emcy emcy;
		uint8_t state;        /* heartbeat */
		uint64_t digital;     /* TPDO1 / RPDO1 raw bits */
		int16_t raw[PAM_CO_ANALOG_CHANNELS_MAX]; /* TPDO2 / RPDO2 */
	} u;
};

/* ---- mapping and scaling ---- */
/* The mapping of docs/can.md's defaults for a node id. */
void pam_co_map_default(struct pam_co_map *map, uint8_t node_id);
/* 0, or -1 with the field and its bound in msg. */
int pam_co_map_check(const struct pam_co_map *map, char *msg, size_t msglen);
/* raw -> SI; -PAM_CO_REJECT_RANGE if raw is outside [raw_min, raw_max]. */
int pam_co_raw_to_si(const struct pam_co_scale *s, int32_t raw, double *si);
/* SI -> raw, rounded to nearest; -PAM_CO_REJECT_RANGE if not finite or the
 * rounded raw value falls outside the span. */
int pam_co_si_to_raw(const struct pam_co_scale *s, double si, int16_t *raw);
/* Same, but a sensor saturates: clamps to the span's end (NaN -> raw_min).
 * Returns 1 if it clamped, 0 if not. */
int pam_co_si_to_raw_saturate(const struct pam_co_scale *s, double si, int16_t *raw);

/* ---- frames ---- */
enum pam_co_kind pam_co_classify(const struct pam_co_map *map, canid_t can_id);
/* Classify and check one frame (ids, format, length, state/command byte).
 * Analog values are not scaled here (see the decode_* functions). */
int pam_co_parse(const struct pam_co_map *map, const struct canfd_frame *f,
		 struct pam_co_msg *out);

void pam_co_encode_nmt(struct canfd_frame *f, uint8_t command, uint8_t node);
/* counter 0: SYNC without data; 1..240: one data byte. */
void pam_co_encode_sync(struct canfd_frame *f, uint8_t counter);
void pam_co_encode_heartbeat(const struct pam_co_map *map, struct canfd_frame *f,
			     uint8_t state);
void pam_co_encode_emcy(const struct pam_co_map *map, struct canfd_frame *f,
			const struct pam_co_emcy *e);

/* Master side. RPDO1 from valve + damper; RPDO2 from u. Reject (frame
 * untouched): -PAM_CO_REJECT_VALUE for an unknown valve mode or a mode whose
 * bit is not mapped, -PAM_CO_REJECT_RANGE for u outside [-1, 1] or NaN. */
int pam_co_encode_rpdo1(const struct pam_co_map *map, struct canfd_frame *f,
			const struct pam_co_outputs *o);
int pam_co_encode_rpdo2(const struct pam_co_map *map, struct canfd_frame *f,
			const struct pam_co_outputs *o);
/* Digital inputs and analog inputs (pressure and position scaled to SI). */
int pam_co_decode_tpdo1(const struct pam_co_map *map, const struct canfd_frame *f,
			struct pam_co_inputs *in);
int pam_co_decode_tpdo2(const struct pam_co_map *map, const struct canfd_frame *f,
			struct pam_co_inputs *in);

/* Node side. Decoders set o->valve and o->damper (RPDO1) or o->u (RPDO2).
 * RPDO1 with fill and exhaust (or prop and another valve bit) together:
 * -PAM_CO_REJECT_VALUE. */
int pam_co_decode_rpdo1(const struct pam_co_map *map, const struct canfd_frame *f,
			struct pam_co_outputs *o);
int pam_co_decode_rpdo2(const struct pam_co_map *map, const struct canfd_frame *f,
			struct pam_co_outputs *o);
/* TPDO1 from in->digital OR the mapped lower_stop / upper_stop / damper. */
void pam_co_encode_tpdo1(const struct pam_co_map *map, struct canfd_frame *f,
			 const struct pam_co_inputs *in);
/* TPDO2 from in->pressure_Pa and in->position_m, saturating like a sensor;
 * channels not mapped send 0. Returns how many channels saturated. */
int pam_co_encode_tpdo2(const struct pam_co_map *map, struct canfd_frame *f,
			const struct pam_co_inputs *in);

#ifdef __cplusplus
}
#endif
#endif /* PAM_CANOPEN401_H */
