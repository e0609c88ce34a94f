#include "core/stage.h"

#include <string.h>

const char *vfb_program_path = "vfb";

const vfb_stage *vfb_stage_find(const char *name) {
  static const vfb_stage *const all[] = {&vfb_stage_closures, &vfb_stage_column1d, &vfb_stage_tfm2d,
                                         &vfb_stage_dem, NULL};
  for (int i = 0; all[i]; i++)
    if (!strcmp(all[i]->name, name)) return all[i];
  return NULL;
}
