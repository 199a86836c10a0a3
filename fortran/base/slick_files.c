/* The one file operation the Fortran standard and a rename cannot do: removing the files
 * of a directory that match a pattern (slick_files.f90's remove_matching), through
 * POSIX glob. */
#include <glob.h>
#include <stdio.h>

int slick_remove_matching(const char *pattern) {
  glob_t found;
  size_t k;
  int removed = 0;
  if (glob(pattern, 0, NULL, &found) != 0) return 0;
  for (k = 0; k < found.gl_pathc; k++)
    if (remove(found.gl_pathv[k]) == 0) removed++;
  globfree(&found);
  return removed;
}
