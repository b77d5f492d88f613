// blockflow_peak_rss CMD [ARGS...]: runs CMD and prints its peak resident set size in kB (the
// child's ru_maxrss from wait4) on stdout; exits with CMD's exit code. Used to show that a run's
// memory does not grow with its length (bench/peak_memory.sh).
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: blockflow_peak_rss CMD [ARGS...]\n");
    return 2;
  }
  const pid_t pid = fork();
  if (pid < 0) {
    std::perror("fork");
    return 2;
  }
  if (pid == 0) {
    execvp(argv[1], argv + 1);
    std::perror(argv[1]);
    _exit(127);
  }
  int status = 0;
  rusage usage{};
  if (wait4(pid, &status, 0, &usage) < 0) {
    std::perror("wait4");
    return 2;
  }
  std::printf("%ld\n", usage.ru_maxrss);  // kB on Linux
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}
