#include "core/stage.h"

#include <string.h>

const char *vfb_program_path = "vfb";

const vfb_stage_entry *vfb_stage_entry_find(const char *name) {
  for (int i = 0; vfb_stage_registry[i]; i++)
    if (vfb_stage_registry[i]->stage && !strcmp(vfb_stage_registry[i]->stage->name, name))
      return vfb_stage_registry[i];
  return NULL;
}

const vfb_stage *vfb_stage_find(const char *name) {
  const vfb_stage_entry *e = vfb_stage_entry_find(name);
  return e ? e->stage : NULL;
}

bool vfb_stage_reads(const vfb_stage_entry *e, const char *section) {
  for (int i = 0; e && e->sections && e->sections[i]; i++)
    if (!strcmp(e->sections[i], section)) return true;
  return false;
}
