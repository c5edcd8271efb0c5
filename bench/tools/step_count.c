// Counts the user-space instructions a program executes between its first two getppid() calls,
// by single-stepping it under ptrace. It exists because valgrind cannot run AVX-512 code and this
// machine's perf has no hardware counters: with it the AVX-512 kernels' instructions per pose are
// counted exactly (bench/ik_instructions.cpp makes the marked call; bench/RESULTS.md, issue 13).
// Slow (a few microseconds a step): keep the marked work to some 100 000 instructions.
//
//   cc -O2 -o build/step_count bench/tools/step_count.c
//   build/step_count PROGRAM [ARGS...]     prints the count
#include <signal.h>
#include <stdio.h>
#include <sys/ptrace.h>
#include <sys/syscall.h>
#include <sys/user.h>
#include <sys/wait.h>
#include <unistd.h>

int main(int argc, char** argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: %s PROGRAM [ARGS...]\n", argv[0]);
    return 2;
  }
  const pid_t pid = fork();
  if (pid == 0) {
    ptrace(PTRACE_TRACEME, 0, 0, 0);
    execv(argv[1], argv + 1);
    perror(argv[1]);
    return 127;
  }
  int status;
  waitpid(pid, &status, 0);
  ptrace(PTRACE_SETOPTIONS, pid, 0, PTRACE_O_TRACESYSGOOD | PTRACE_O_EXITKILL);
  // Run at full speed to the end of the first getppid(): syscall stops alternate entry and exit.
  int entering = 1;
  for (;;) {
    ptrace(PTRACE_SYSCALL, pid, 0, 0);
    waitpid(pid, &status, 0);
    if (WIFEXITED(status)) {
      fprintf(stderr, "the program made no getppid() call\n");
      return 1;
    }
    if (WIFSTOPPED(status) && WSTOPSIG(status) == (SIGTRAP | 0x80)) {
      struct user_regs_struct regs;
      ptrace(PTRACE_GETREGS, pid, 0, &regs);
      if (!entering && regs.orig_rax == SYS_getppid) break;
      entering = !entering;
    }
  }
  // Step to the second getppid()'s syscall instruction (0f 05 with rax = SYS_getppid).
  unsigned long long count = 0;
  for (;;) {
    ptrace(PTRACE_SINGLESTEP, pid, 0, 0);
    waitpid(pid, &status, 0);
    if (WIFEXITED(status)) {
      fprintf(stderr, "the program made no second getppid() call\n");
      return 1;
    }
    ++count;
    struct user_regs_struct regs;
    ptrace(PTRACE_GETREGS, pid, 0, &regs);
    const long word = ptrace(PTRACE_PEEKTEXT, pid, regs.rip, 0);
    if ((word & 0xffff) == 0x050f && regs.rax == SYS_getppid) break;
  }
  printf("%llu\n", count);
  kill(pid, SIGKILL);
  return 0;
}
