/* pamhil_recording.c - the CSV schema of a recording and its one writer
 * (pamhil_recording.h). The table is the schema: the header, the row and
 * the documentation of the columns (docs/topics.md) follow it.
 */
#include <inttypes.h>
#include <string.h>

#include "pamhil_recording.h"

#define ROW(field) offsetof(struct pamhil_recording_row, field)
#define STATE(field) offsetof(struct pamhil_recording_row, state.field)

const struct pamhil_recording_column pamhil_recording_columns[] = {
	{"period", "", PAMHIL_REC_U64, STATE(seq), false, "period index (PlantState.seq)"},
	{"t_s", "s", PAMHIL_REC_F64, STATE(t_sim_s), false, "plant time at the end of the period"},
	{"t_mono_ns", "ns", PAMHIL_REC_I64, STATE(t_mono_ns), false,
	 "server CLOCK_MONOTONIC at the end of the period"},
	{"x_m", "m", PAMHIL_REC_F64, STATE(x_m), false, "muscle contraction (measured in rig mode)"},
	{"v_m_s", "m/s", PAMHIL_REC_F64, STATE(v_m_s), false, "x'"},
	{"a_m_s2", "m/s^2", PAMHIL_REC_F64, STATE(a_m_s2), false, "x''"},
	{"pressure_MPa_gauge", "MPa", PAMHIL_REC_F64, STATE(pressure_MPa_gauge), false,
	 "bladder pressure p - p_A"},
	{"force_N", "N", PAMHIL_REC_F64, STATE(force_N), false, "muscle force T(x, p)"},
	{"arm_position_m", "m", PAMHIL_REC_F64, STATE(arm_position_m), false, "X_M = K x"},
	{"arm_velocity_m_s", "m/s", PAMHIL_REC_F64, STATE(arm_velocity_m_s), false, "X_M'"},
	{"arm_accel_m_s2", "m/s^2", PAMHIL_REC_F64, STATE(arm_accel_m_s2), false, "X_M''"},
	{"true_x_m", "m", PAMHIL_REC_F64, ROW(true_x_m), true,
	 "the plant's own (sim) or the twin's (rig) x"},
	{"true_pressure_MPa_gauge", "MPa", PAMHIL_REC_F64, ROW(true_pressure_MPa_gauge), true,
	 "the plant's own (sim) or the twin's (rig) p - p_A"},
	{"load_kg", "kg", PAMHIL_REC_F64, STATE(load_kg), false, "load mass the plant carries"},
	{"operator_force_N", "N", PAMHIL_REC_F64, STATE(operator_force_N), false, "operator force Q"},
	{"valve_mode", "", PAMHIL_REC_I32, STATE(valve_mode), false, "VALVE_* applied"},
	{"valve_u", "", PAMHIL_REC_F64, STATE(valve_u), false, "proportional set point, -1..1"},
	{"damper", "", PAMHIL_REC_BOOL, STATE(damper_engaged), false, "hydraulic damper engaged"},
	{"contact", "", PAMHIL_REC_I32, ROW(contact), true, "0 free, 1 on the lower stop, 2 upper"},
	{"safety_state", "", PAMHIL_REC_I32, STATE(safety_state), false, "SAFETY_*"},
	{"safety_cause", "", PAMHIL_REC_I32, STATE(safety_cause), false, "CAUSE_*"},
	{"last_valve_seq", "", PAMHIL_REC_U64, STATE(last_valve_seq), false,
	 "seq of the ValveCommand applied"},
	{"last_operator_seq", "", PAMHIL_REC_U64, STATE(last_operator_seq), false,
	 "seq of the OperatorInput applied"},
	{"faults", "", PAMHIL_REC_U32, STATE(faults), false, "bit 1 << FAULT_* per active fault"},
	{"measured", "", PAMHIL_REC_BOOL, STATE(measured), false, "rig: x and p from the sensors"},
	{"residual_x_m", "m", PAMHIL_REC_F64, STATE(residual_x_m), false, "rig: measured - twin"},
	{"residual_pressure_MPa", "MPa", PAMHIL_REC_F64, STATE(residual_pressure_MPa), false,
	 "rig: measured - twin"},
};

const size_t pamhil_recording_column_count =
	sizeof pamhil_recording_columns / sizeof pamhil_recording_columns[0];

void pamhil_recording_write_header(FILE *f)
{
	for (size_t i = 0; i < pamhil_recording_column_count; i++) {
		if (i > 0)
			fputc(',', f);
		fputs(pamhil_recording_columns[i].name, f);
	}
	fputc('\n', f);
}

/* One cell. The field is copied out, not cast in place: no alignment is
 * assumed of an offset. */
static int format_cell(char *out, size_t len, const struct pamhil_recording_column *c,
		       const struct pamhil_recording_row *r)
{
	const char *p = (const char *)r + c->offset;
	union {
		uint64_t u64;
		int64_t i64;
		int32_t i32;
		uint32_t u32;
		bool b;
		double f64;
	} v;
	if (c->server_only && !r->have_server_columns)
		return 0;
	switch (c->type) {
	case PAMHIL_REC_U64:
		memcpy(&v.u64, p, sizeof v.u64);
		return snprintf(out, len, "%" PRIu64, v.u64);
	case PAMHIL_REC_I64:
		memcpy(&v.i64, p, sizeof v.i64);
		return snprintf(out, len, "%" PRId64, v.i64);
	case PAMHIL_REC_I32:
		memcpy(&v.i32, p, sizeof v.i32);
		return snprintf(out, len, "%d", (int)v.i32);
	case PAMHIL_REC_U32:
		memcpy(&v.u32, p, sizeof v.u32);
		return snprintf(out, len, "%u", (unsigned)v.u32);
	case PAMHIL_REC_BOOL:
		memcpy(&v.b, p, sizeof v.b);
		return snprintf(out, len, "%d", v.b ? 1 : 0);
	case PAMHIL_REC_F64:
		memcpy(&v.f64, p, sizeof v.f64);
		return snprintf(out, len, "%.17g", v.f64);
	}
	return 0;
}

void pamhil_recording_write_row(FILE *f, const struct pamhil_recording_row *r)
{
	/* 27 cells of at most 24 characters ("-2.2250738585072014e-308") and commas */
	char line[1024];
	size_t used = 0;
	for (size_t i = 0; i < pamhil_recording_column_count && used + 3 < sizeof line; i++) {
		if (i > 0)
			line[used++] = ',';
		size_t room = sizeof line - used - 2; /* the newline and the NUL */
		int n = format_cell(line + used, room + 1, &pamhil_recording_columns[i], r);
		if (n > 0)
			used += (size_t)n < room ? (size_t)n : room;
	}
	line[used++] = '\n';
	line[used] = '\0';
	fputs(line, f);
}
