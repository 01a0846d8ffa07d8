/* can_config.h - the [can] section of the pamhild config (and of pamrig-emu):
 * interface, node id, timeouts, bit and channel mapping, and the linear
 * scaling of each analog channel. Parsing and validation happen at startup
 * (not RT); the RT path only reads the validated struct. docs/can.md lists
 * every key with its default and bounds (pam_can_config_describe prints them).
 */
#ifndef PAM_CAN_CONFIG_H
#define PAM_CAN_CONFIG_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "canopen401.h"

#ifdef __cplusplus
extern "C" {
#endif

#define PAM_CAN_IFACE_MAX 16 /* IFNAMSIZ */

enum pam_can_pressure_unit { PAM_CAN_UNIT_PA, PAM_CAN_UNIT_KPA, PAM_CAN_UNIT_MPA, PAM_CAN_UNIT_BAR };
enum pam_can_pressure_ref { PAM_CAN_GAUGE = 0, PAM_CAN_ABSOLUTE = 1 };
enum pam_can_length_unit { PAM_CAN_UNIT_M, PAM_CAN_UNIT_MM };
enum pam_can_position_quantity { PAM_CAN_CONTRACTION = 0, PAM_CAN_ARM = 1 };

/* One analog input channel: raw_min..raw_max <-> value_min..value_max in unit. */
struct pam_can_analog_cfg {
	int32_t raw_min, raw_max;
	double value_min, value_max; /* in unit */
	int unit;                    /* pam_can_pressure_unit or pam_can_length_unit */
	int reference;               /* pressure: pam_can_pressure_ref; position: quantity */
	unsigned channel;            /* TPDO2 channel index */
};

struct pam_can_config {
	char iface[PAM_CAN_IFACE_MAX];
	unsigned node_id;              /* 1..127 */
	unsigned bitrate;              /* note only: the interface is set up with ip(8) */
	bool fd;                       /* CAN FD frames (CAN_RAW_FD_FRAMES) */
	bool rx_all;                   /* kernel filter off: count foreign ids too */
	unsigned heartbeat_timeout_ms; /* no heartbeat this long -> heartbeat_lost */
	unsigned heartbeat_period_ms;  /* the node's producer time (pamrig-emu uses it) */
	unsigned pdo_stale_syncs;      /* no TPDO2 for this many SYNCs -> pdo_stale */
	unsigned nmt_retry_ms;         /* min. interval between NMT starts to a pre-op node */
	unsigned sync_counter;         /* 0: SYNC without counter; 2..240: overflow value */
	double velocity_filter_ms;     /* first-order low pass on d(position)/dt; 0: none */
	double velocity_period_ms;     /* > 0: time per SYNC for d/dt; 0: the SYNCs' send times */
	double p_atm_Pa;               /* gauge -> absolute */
	double lever_K;                /* X_M = K x: arm <-> contraction */
	unsigned do_bytes, di_bytes, ao_channels, ai_channels;
	int bit_fill, bit_exhaust, bit_damper, bit_prop;
	int in_bit_lower_stop, in_bit_upper_stop, in_bit_damper;
	struct pam_can_analog_cfg pressure, position;
	int32_t prop_raw_min, prop_raw_max; /* raw at u = -1 and u = +1 */
	unsigned prop_channel;
};

/* docs/can.md's defaults (node 1 on can0, 1 MPa gauge / +-0.4 m sensors). */
void pam_can_config_default(struct pam_can_config *cfg);
/* Set one key from text. 0, or -1 with one line naming the key and its bound
 * in msg; *cfg is unchanged on error. */
int pam_can_config_set(struct pam_can_config *cfg, const char *key, const char *value,
		       char *msg, size_t msglen);
/* Cross-key checks (bits and channels distinct and in range, spans distinct,
 * timeout above the heartbeat period). 0, or -1 with the reason in msg. */
int pam_can_config_validate(const struct pam_can_config *cfg, char *msg, size_t msglen);
/* The i-th key in the order of pam_can_config_describe() with its value in
 * cfg; false past the last. */
enum pam_can_key_type { PAM_CAN_KEY_STRING, PAM_CAN_KEY_UINT, PAM_CAN_KEY_INT,
			PAM_CAN_KEY_DOUBLE, PAM_CAN_KEY_BOOL, PAM_CAN_KEY_ENUM };
struct pam_can_key_info {
	const char *key;
	enum pam_can_key_type type;
	double lo, hi;       /* inclusive; a string's length */
	const char *unit;    /* "" for none */
	const char *meaning;
	char names[96];      /* an enum's "a|b|c" */
	char bound[96];      /* "1..127", "1..15 chars", "true|false", the names */
	char value[64];      /* cfg's, as pam_can_config_set() takes it */
};
bool pam_can_config_key_info(size_t i, const struct pam_can_config *cfg,
			     struct pam_can_key_info *out);
/* Every key: meaning, unit, default, bounds. */
void pam_can_config_describe(FILE *out);
/* The effective values as an INI [can] section. */
void pam_can_config_write(const struct pam_can_config *cfg, FILE *out);
/* The codec mapping (scales converted to SI); cfg must be valid. */
void pam_can_config_to_map(const struct pam_can_config *cfg, struct pam_co_map *map);
/* Sensor value (the sensor's SI quantity) <-> plant quantity. */
double pam_can_pressure_to_abs_Pa(const struct pam_can_config *cfg, double sensor_Pa);
double pam_can_pressure_from_abs_Pa(const struct pam_can_config *cfg, double p_abs_Pa);
double pam_can_position_to_contraction_m(const struct pam_can_config *cfg, double sensor_m);
double pam_can_position_from_contraction_m(const struct pam_can_config *cfg, double x_m);

#ifdef __cplusplus
}
#endif
#endif /* PAM_CAN_CONFIG_H */
