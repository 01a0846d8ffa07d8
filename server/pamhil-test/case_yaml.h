/* case_yaml.h - the parts of the case-file parser (case_file.h is their
 * API): case_yaml.c reads the top level, server and controller and runs the
 * others on the file's tree: case_yaml_timeline.c the profiles and faults,
 * case_yaml_sweep.c the sweep, case_yaml_expect.c the expectations. Each
 * fills p->c and returns 0, or -1 after the one message (yaml_get.h). */
#ifndef PAMHIL_TEST_CASE_YAML_H
#define PAMHIL_TEST_CASE_YAML_H

#include <math.h>

#include "case.h"
#include "yaml_get.h"
#include "yaml_tree.h"

#define GOT 48  /* a ycx_got() buffer */
#define WANT 96 /* a ybound_text() buffer */

struct parse {
	struct ycx x;
	struct test_case *c;
	const struct ynode *sweep; /* its position for expansion errors */
	double force_max_N;        /* [server] operator_force_max_N */
};

static const struct ybound any_number = {-INFINITY, INFINITY, false, false, ""};

/* Each reads its key(s) of the file's top-level map root (after the
 * duration, server and controller: they bound the rest). */
int case_yaml_profiles(struct parse *p, const struct ynode *root); /* reference(_velocity), operator_force */
int case_yaml_faults(struct parse *p, const struct ynode *root);
int case_yaml_sweep(struct parse *p, const struct ynode *root);    /* after faults */
int case_yaml_expect(struct parse *p, const struct ynode *root);   /* after all the others */

#endif
