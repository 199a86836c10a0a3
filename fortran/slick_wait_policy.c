/* The executable's OpenMP threads wait passively (sleep) between parallel loops unless
 * OMP_WAIT_POLICY says otherwise. Spinning threads collapse on a shared machine: cr092
 * on two threads took twice as long as on one while two other runs were busy
 * (docs/performance.md). libgomp reads its environment when it is loaded, before any
 * code of the program runs, so the variable is set and the program starts again once.
 * (The Python package sets it before it loads the extension.) */
#include <stdlib.h>
#include <unistd.h>

__attribute__((constructor)) static void prefer_passive_waiting(int argc, char **argv,
                                                                 char **envp) {
  (void)argc;
  (void)envp;
  if (getenv("OMP_WAIT_POLICY") != NULL) return;
  if (setenv("OMP_WAIT_POLICY", "passive", 1) != 0) return;
  execv("/proc/self/exe", argv);
  /* Where /proc is missing the program goes on as it is, spinning. */
}
