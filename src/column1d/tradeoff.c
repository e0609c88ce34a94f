#include "core/stage.h"
const vfb_command vfb_column1d_commands[] = {{NULL, NULL, NULL}};
