/* client_convert.h - the wire types (idlc's, idl/pamhil.idl) into the plain
 * structs of pamhil/client.h, field for field. client_convert.c asserts at
 * compile time that both have the same fields in the same order, and that
 * every PAMHIL_* constant is the IDL's.
 */
#ifndef CLIENT_CONVERT_H
#define CLIENT_CONVERT_H

#include "pamhil.h"
#include "pamhil/client.h"

void client_state_of(struct pamhil_state *out, const pamhil_PlantState *in);
void client_status_of(struct pamhil_status *out, const pamhil_ServerStatus *in);
void client_event_of(struct pamhil_safety_event *out, const pamhil_SafetyEvent *in);
void client_reference_of(struct pamhil_reference *out, const pamhil_Reference *in);
void client_reply_of(struct pamhil_step_reply *out, const pamhil_StepReply *in);
void client_valve_of(struct pamhil_valve_command *out, const pamhil_ValveCommand *in);
void client_operator_of(struct pamhil_operator_input *out, const pamhil_OperatorInput *in);
void client_disturbance_of(struct pamhil_disturbance *out, const pamhil_Disturbance *in);
void client_request_of(struct pamhil_step_request *out, const pamhil_StepRequest *in);
void client_command_of(struct pamhil_server_command *out, const pamhil_ServerCommand *in);

#endif /* CLIENT_CONVERT_H */
