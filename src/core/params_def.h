/**
 * # Shorthands for parameter tables
 *
 * For the `vfb_param_def` tables of src/core/params.c and src/<stage>/params.c
 * only (the short names would collide elsewhere): one line per key.
 */
#ifndef VFB_PARAMS_DEF_H
#define VFB_PARAMS_DEF_H

#include "core/scene.h"

#define NUM(sec, key, def, lo, hi, fl, unit, doc)                                                  \
  { sec, key, VFB_P_NUM, def, lo, hi, fl, NULL, unit, doc }
#define INT(sec, key, def, lo, hi, fl, unit, doc)                                                  \
  { sec, key, VFB_P_INT, def, lo, hi, fl, NULL, unit, doc }
#define CHOICE(sec, key, def, choices, doc)                                                        \
  { sec, key, VFB_P_CHOICE, def, 0, 0, 0, choices, "-", doc }
#define BOOL(sec, key, def, doc)                                                                   \
  { sec, key, VFB_P_BOOL, def, 0, 0, 0, NULL, "-", doc }
#define STR(sec, key, def, doc)                                                                    \
  { sec, key, VFB_P_STR, def, 0, 0, 0, NULL, "-", doc }

#endif
