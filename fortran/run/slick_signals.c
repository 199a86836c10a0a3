/* Ctrl-C and SIGTERM during a run: the handler only records the signal; the time loop
 * polls it between steps, then writes what it has and stops (slick_signals.f90).
 * The previous handlers (Python's, when the solver runs inside the extension) are
 * restored when the run ends. */
#include <signal.h>
#include <string.h>

static volatile sig_atomic_t requested = 0;
static struct sigaction previous_int, previous_term;

static void record_signal(int signal_number) { requested = signal_number; }

/* A signal the process was started ignoring stays ignored: a shell script's background
 * job ignores Ctrl-C, which is meant for the foreground. */
static void catch_one(int signal_number, struct sigaction *previous) {
  struct sigaction action;
  sigaction(signal_number, NULL, previous);
  if (previous->sa_handler == SIG_IGN) return;
  memset(&action, 0, sizeof action);
  action.sa_handler = record_signal;
  sigemptyset(&action.sa_mask);
  sigaction(signal_number, &action, NULL);
}

void slick_catch_signals(void) {
  requested = 0;
  catch_one(SIGINT, &previous_int);
  catch_one(SIGTERM, &previous_term);
}

void slick_release_signals(void) {
  sigaction(SIGINT, &previous_int, NULL);
  sigaction(SIGTERM, &previous_term, NULL);
}

int slick_signal_requested(void) { return (int)requested; }
