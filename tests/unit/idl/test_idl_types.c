/* test_idl_types.c - the generated description of idl/pamhil.idl
 * (idl/pamhil_types.h) against idlc's C types: every field's size is its
 * kind's times its count, the fields tile each type in order (only alignment
 * padding between, none left at the end but padding), every enumeration's
 * values are idlc's constants, the wire names are the ones programs print,
 * safety/'s numbers and names equal the IDL's, and the recording's columns of
 * PlantState fields are those fields.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "pam_safety.h"
#include "pamhil_recording.h"
#include "pamhil_types.h"

static size_t kind_size(const struct pamhil_field *f)
{
	switch (f->kind) {
	case PAMHIL_KIND_U32:
	case PAMHIL_KIND_I32: return 4;
	case PAMHIL_KIND_U64:
	case PAMHIL_KIND_I64:
	case PAMHIL_KIND_F64: return 8;
	case PAMHIL_KIND_BOOL: return sizeof(bool);
	case PAMHIL_KIND_STRUCT: return f->type->size;
	case PAMHIL_KIND_STRING: return f->size; /* char[bound + 1] */
	}
	return 0;
}

static void test_fields_tile_the_types(void **state)
{
	(void)state;
	assert_int_equal(pamhil_type_count, 11);
	for (unsigned t = 0; t < pamhil_type_count; t++) {
		const struct pamhil_type *ty = pamhil_types[t];
		size_t end = 0;
		for (unsigned i = 0; i < ty->n_fields; i++) {
			const struct pamhil_field *f = &ty->fields[i];
			assert_int_equal(f->size, kind_size(f) * (f->kind == PAMHIL_KIND_STRING ? 1 : f->count));
			assert_true(f->offset >= end);
			assert_true(f->offset - end < 8);
			end = f->offset + f->size;
			assert_ptr_equal(pamhil_type_field(ty, f->name), f);
		}
		assert_true(end <= ty->size && ty->size - end < 8);
		assert_ptr_equal(pamhil_type_by_name(ty->name), ty);
		assert_ptr_equal(pamhil_type_by_name(ty->scoped_name), ty);
		if (ty != &pamhil_type_TimingStats) {
			assert_string_equal(ty->fields[0].name, "rig_id");
			assert_true(ty->fields[0].key);
			assert_string_equal(ty->fields[1].name, "seq");
		}
	}
	assert_int_equal(pamhil_type_PlantState.size, sizeof(pamhil_PlantState));
	assert_int_equal(pamhil_type_ServerStatus.size, sizeof(pamhil_ServerStatus));
	assert_ptr_equal(pamhil_type_by_name("pamhil_ServerStatus"), &pamhil_type_ServerStatus);
	assert_null(pamhil_type_by_name("Nothing"));
}

static void test_members_as_idlc_has_them(void **state)
{
	(void)state;
	const struct pamhil_field *f = pamhil_type_field(&pamhil_type_ServerStatus, "rejected");
	assert_int_equal(f->count, pamhil_REJECT_COUNT);
	assert_int_equal(f->offset, offsetof(pamhil_ServerStatus, rejected));
	assert_ptr_equal(f->enumeration, &pamhil_enum_REJECT);
	assert_int_equal(f->enum_use, PAMHIL_ENUM_INDEX);
	f = pamhil_type_field(&pamhil_type_ServerStatus, "command_reason");
	assert_int_equal(f->kind, PAMHIL_KIND_STRING);
	assert_int_equal(f->size, sizeof(((pamhil_ServerStatus *)0)->command_reason));
	f = pamhil_type_field(&pamhil_type_ServerStatus, "wake_latency");
	assert_ptr_equal(f->type, &pamhil_type_TimingStats);
	f = pamhil_type_field(&pamhil_type_PlantState, "safety_cause");
	assert_ptr_equal(f->enumeration, &pamhil_enum_CAUSE);
	assert_int_equal(f->enum_use, PAMHIL_ENUM_VALUE);
	f = pamhil_type_field(&pamhil_type_PlantState, "faults");
	assert_ptr_equal(f->enumeration, &pamhil_enum_FAULT);
	assert_int_equal(f->enum_use, PAMHIL_ENUM_BITS);
	f = pamhil_type_field(&pamhil_type_SafetyEvent, "actions");
	assert_int_equal(f->enum_use, PAMHIL_ENUM_BITS);
	assert_string_equal(pamhil_type_field(&pamhil_type_PlantState, "arm_velocity_m_s")->unit, "m/s");
	assert_string_equal(pamhil_type_field(&pamhil_type_PlantState, "pressure_MPa_gauge")->unit,
			    "MPa gauge");
	/* every enumerated field names the enumeration of its comment */
	for (unsigned t = 0; t < pamhil_type_count; t++)
		for (unsigned i = 0; i < pamhil_types[t]->n_fields; i++) {
			const struct pamhil_field *g = &pamhil_types[t]->fields[i];
			if (g->enumeration != NULL)
				assert_non_null(strstr(g->desc, g->enumeration->prefix));
		}
}

#define ASSERT_ENUM(e, count) assert_int_equal((e).n_values, count)

static void test_enums_are_idlc_constants(void **state)
{
	(void)state;
	ASSERT_ENUM(pamhil_enum_CAUSE, pamhil_CAUSE_COUNT);
	ASSERT_ENUM(pamhil_enum_REJECT, pamhil_REJECT_COUNT);
	ASSERT_ENUM(pamhil_enum_FAULT, pamhil_FAULT_KIND_COUNT);
	int32_t v = -1;
	assert_int_equal(pamhil_enum_value(&pamhil_enum_CAUSE, "load_separation", &v), 0);
	assert_int_equal(v, pamhil_CAUSE_LOAD_SEPARATION);
	assert_int_equal(pamhil_enum_value(&pamhil_enum_CAUSE, "residual", &v), 0);
	assert_int_equal(v, pamhil_CAUSE_RESIDUAL);
	assert_int_equal(pamhil_enum_value(&pamhil_enum_CAUSE, "CAUSE_RESIDUAL", &v), -1); /* wire names only */
	assert_int_equal(pamhil_enum_value(&pamhil_enum_CAUSE, "nothing", &v), -1);
	assert_int_equal(pamhil_enum_value(&pamhil_enum_VALVE, "proportional", &v), 0);
	assert_int_equal(v, pamhil_VALVE_PROPORTIONAL);
	assert_int_equal(pamhil_enum_value(&pamhil_enum_ACTION, "block_commands", &v), 0);
	assert_int_equal(v, pamhil_ACTION_BLOCK_COMMANDS);
	assert_int_equal(pamhil_enum_value(&pamhil_enum_SERVER, "record_start", &v), 0);
	assert_int_equal(v, pamhil_SERVER_RECORD_START);
	assert_ptr_equal(pamhil_enum_by_prefix("MODE"), &pamhil_enum_MODE);
	assert_null(pamhil_enum_by_prefix("NOPE"));
	/* the spellings programs printed before the names came from here */
	assert_string_equal(pamhil_cause_name(pamhil_CAUSE_OVERSPEED), "overspeed");
	assert_string_equal(pamhil_cause_name(pamhil_CAUSE_CAN_ERROR_PASSIVE), "can_error_passive");
	assert_string_equal(pamhil_cause_name(99), "unknown");
	assert_string_equal(pamhil_mode_name(pamhil_MODE_LOCKSTEP), "lockstep");
	assert_string_equal(pamhil_valve_name(pamhil_VALVE_EXHAUST), "exhaust");
	assert_string_equal(pamhil_fault_name(pamhil_FAULT_SENSOR_NOISE), "sensor_noise");
	assert_string_equal(pamhil_sensor_name(pamhil_SENSOR_POSITION), "position");
	assert_string_equal(pamhil_safety_state_name(pamhil_SAFETY_TRIPPED), "tripped");
	assert_string_equal(pamhil_reject_name(pamhil_REJECT_SERVER_COMMAND), "server_command");
	assert_string_equal(pamhil_reject_name(-1), "unknown");
}

static void test_safety_numbers_are_the_idl_s(void **state)
{
	(void)state;
	assert_int_equal(PAM_CAUSE_COUNT, pamhil_CAUSE_COUNT);
	for (unsigned i = 0; i < pamhil_enum_CAUSE.n_values; i++) {
		const struct pamhil_enum_value *e = &pamhil_enum_CAUSE.values[i];
		assert_string_equal(pam_trip_cause_name((enum pam_trip_cause)e->value), e->name);
		assert_int_equal(pam_trip_cause_from_name(e->name), e->value);
	}
	assert_int_equal(PAM_CAUSE_RESIDUAL, pamhil_CAUSE_RESIDUAL);
	assert_int_equal(PAM_CAUSE_WATCHDOG, pamhil_CAUSE_WATCHDOG);
	assert_int_equal(PAM_SAFETY_NORMAL, pamhil_SAFETY_NORMAL);
	assert_int_equal(PAM_SAFETY_TRIPPED, pamhil_SAFETY_TRIPPED);
	assert_string_equal(pam_safety_state_name(PAM_SAFETY_TRIPPED), "tripped");
	assert_int_equal(PAM_ACTION_DAMPER, pamhil_ACTION_DAMPER);
	assert_int_equal(PAM_ACTION_VALVE_HOLD, pamhil_ACTION_VALVE_HOLD);
	assert_int_equal(PAM_ACTION_VALVE_SAFE, pamhil_ACTION_VALVE_SAFE);
	assert_int_equal(PAM_ACTION_BLOCK_COMMANDS, pamhil_ACTION_BLOCK_COMMANDS);
	assert_int_equal(PAM_SAFETY_VALVE_PROPORTIONAL, pamhil_VALVE_PROPORTIONAL);
	assert_int_equal(PAM_SAFETY_VALVE_EXHAUST, pamhil_VALVE_EXHAUST);
}

/* the CSV schema's columns of PlantState fields are those fields: every
 * PlantState field but rig_id is one column, at its offset, of its kind */
static void test_recording_columns_are_the_fields(void **state)
{
	(void)state;
	static const enum pamhil_recording_type kind_of[] = {
		[PAMHIL_KIND_U32] = PAMHIL_REC_U32, [PAMHIL_KIND_I32] = PAMHIL_REC_I32,
		[PAMHIL_KIND_U64] = PAMHIL_REC_U64, [PAMHIL_KIND_I64] = PAMHIL_REC_I64,
		[PAMHIL_KIND_F64] = PAMHIL_REC_F64, [PAMHIL_KIND_BOOL] = PAMHIL_REC_BOOL,
	};
	const size_t base = offsetof(struct pamhil_recording_row, state);
	unsigned from_state = 0;
	for (size_t c = 0; c < pamhil_recording_column_count; c++)
		from_state += !pamhil_recording_columns[c].server_only;
	assert_int_equal(from_state, pamhil_type_PlantState.n_fields - 1);
	for (unsigned i = 1; i < pamhil_type_PlantState.n_fields; i++) {
		const struct pamhil_field *f = &pamhil_type_PlantState.fields[i];
		size_t c = 0;
		while (c < pamhil_recording_column_count &&
		       (pamhil_recording_columns[c].server_only ||
			pamhil_recording_columns[c].offset != base + f->offset))
			c++;
		if (c == pamhil_recording_column_count)
			fail_msg("PlantState.%s has no column in the recording", f->name);
		assert_int_equal(pamhil_recording_columns[c].type, kind_of[f->kind]);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_fields_tile_the_types),
		cmocka_unit_test(test_members_as_idlc_has_them),
		cmocka_unit_test(test_enums_are_idlc_constants),
		cmocka_unit_test(test_safety_numbers_are_the_idl_s),
		cmocka_unit_test(test_recording_columns_are_the_fields),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
