#include "column1d/column1d.h"
int vfb_column1d_figures(const vfb_column *c, const char *dir, double t_end, double period) {
  (void)c; (void)dir; (void)t_end; (void)period; return 0;
}
