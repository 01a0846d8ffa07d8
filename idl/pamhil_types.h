/* pamhil_types.h - the one description of every type and enumeration of
 * idl/pamhil.idl: for each struct its fields (IDL name, C offset and size in
 * idlc's pamhil_* type, kind, count, key, unit, the IDL comment, and for an
 * enumerated field the constants it takes), and for each constant prefix
 * (CAUSE, MODE, VALVE, FAULT, SENSOR, SAFETY, ACTION, SERVER, REJECT) its
 * constants with their lower-case wire names ("overspeed",
 * "load_separation"): what every program prints. The tables are generated
 * at build time by idl/gen_types.py; tests/unit/idl checks them against
 * idlc's types. Pure data and lookups: no DDS calls, no allocation.
 */
#ifndef PAMHIL_TYPES_H
#define PAMHIL_TYPES_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "pamhil.h"

enum pamhil_kind {
	PAMHIL_KIND_U32,
	PAMHIL_KIND_I32,
	PAMHIL_KIND_U64,
	PAMHIL_KIND_I64,
	PAMHIL_KIND_F64,
	PAMHIL_KIND_BOOL,
	PAMHIL_KIND_STRING, /* char[size], NUL-terminated (an IDL string<size - 1>) */
	PAMHIL_KIND_STRUCT, /* a nested type (field.type) */
};

/* how an enumerated field uses its constants */
enum pamhil_enum_use {
	PAMHIL_ENUM_NONE,
	PAMHIL_ENUM_VALUE, /* the field is one of them */
	PAMHIL_ENUM_BITS,  /* a bit set (1 << constant, or the constants as bits) */
	PAMHIL_ENUM_INDEX, /* an array indexed by them */
};

struct pamhil_enum_value {
	const char *idl_name; /* "CAUSE_OVERSPEED" */
	const char *name;     /* "overspeed": the wire name programs print */
	int32_t value;
	const char *desc; /* the IDL comment, "" when none */
};

struct pamhil_enum {
	const char *prefix; /* "CAUSE" */
	const struct pamhil_enum_value *values;
	unsigned n_values;
};

struct pamhil_type;

struct pamhil_field {
	const char *name;
	enum pamhil_kind kind;
	size_t offset, size; /* of the member in the C type (size: all of an array) */
	unsigned count;      /* elements: 1, or the IDL array's length */
	bool key;            /* @key */
	const char *unit;    /* from the name's suffix ("m/s"), "" when none */
	const char *desc;    /* the IDL comment, "" when none */
	const struct pamhil_enum *enumeration; /* NULL: not enumerated */
	enum pamhil_enum_use enum_use;
	const struct pamhil_type *type; /* PAMHIL_KIND_STRUCT */
};

struct pamhil_type {
	const char *name;        /* "PlantState" */
	const char *scoped_name; /* "pamhil::PlantState": the MCAP / Foxglove schema name */
	size_t size;             /* sizeof the C type */
	const struct pamhil_field *fields;
	unsigned n_fields;
	const char *desc; /* the IDL comment above the struct, "" when none */
};

/* every struct of the IDL, in IDL order, and every enumeration */
extern const struct pamhil_type *const pamhil_types[];
extern const unsigned pamhil_type_count;
extern const struct pamhil_enum *const pamhil_enums[];
extern const unsigned pamhil_enum_count;

extern const struct pamhil_type pamhil_type_ValveCommand, pamhil_type_OperatorInput,
	pamhil_type_Disturbance, pamhil_type_PlantState, pamhil_type_SafetyEvent,
	pamhil_type_TimingStats, pamhil_type_ServerStatus, pamhil_type_StepRequest,
	pamhil_type_StepReply, pamhil_type_Reference, pamhil_type_ServerCommand;
extern const struct pamhil_enum pamhil_enum_VALVE, pamhil_enum_MODE, pamhil_enum_FAULT,
	pamhil_enum_SENSOR, pamhil_enum_SAFETY, pamhil_enum_CAUSE, pamhil_enum_ACTION,
	pamhil_enum_SERVER, pamhil_enum_REJECT;

/* "PlantState", "pamhil::PlantState" or the topic name "pamhil_PlantState";
 * NULL if none. */
const struct pamhil_type *pamhil_type_by_name(const char *name);
/* the field of that name, NULL if none */
const struct pamhil_field *pamhil_type_field(const struct pamhil_type *t, const char *name);
/* "CAUSE" -> its enumeration, NULL if none */
const struct pamhil_enum *pamhil_enum_by_prefix(const char *prefix);

/* the wire name of value v ("overspeed"), "unknown" when v is none of them */
const char *pamhil_enum_name(const struct pamhil_enum *e, int32_t v);
/* the value of a wire name ("load_separation"): 0, or -1 if none */
int pamhil_enum_value(const struct pamhil_enum *e, const char *name, int32_t *v);

/* the names every program prints, "unknown" out of range */
const char *pamhil_cause_name(int32_t cause);        /* CAUSE_*: "none", "overspeed", ... */
const char *pamhil_safety_state_name(int32_t state); /* SAFETY_*: "normal", "tripped" */
const char *pamhil_mode_name(int32_t mode);          /* MODE_*: "sim", "lockstep", "rig" */
const char *pamhil_valve_name(int32_t mode);         /* VALVE_*: "exhaust", ..., "proportional" */
const char *pamhil_fault_name(int32_t kind);         /* FAULT_*: "load_separation", ... */
const char *pamhil_sensor_name(int32_t channel);     /* SENSOR_*: "pressure", "position" */
const char *pamhil_reject_name(int cause);           /* REJECT_*: "not_finite", "u_range", ... */

#endif /* PAMHIL_TYPES_H */
