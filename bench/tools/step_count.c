// Counts the user-space instructions a program executes between its first two getppid() calls,
// by single-stepping it under ptrace. It exists because valgrind cannot run AVX-512 code and this
// machine's perf has no hardware counters: with it the AVX-512 kernels' instructions per pose are
// counted exactly (bench/ik_instructions.cpp makes the marked call; bench/RESULTS.md,
// "General-pose IK and FK").
// Slow (a few microseconds a step): keep the marked work to some 100 000 instructions.
// With --histogram FILE it also writes how often each instruction of PROGRAM itself ran, as
// "address count" lines (addresses as objdump prints them, for a PIE or not), which
// bench/tools/instruction_mix.py turns into the instruction mix.
//
//   cc -O2 -o build/step_count bench/tools/step_count.c
//   build/step_count [--histogram FILE] PROGRAM [ARGS...]     prints the count
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ptrace.h>
#include <sys/syscall.h>
#include <sys/user.h>
#include <sys/wait.h>
#include <unistd.h>

// Instruction addresses and how often each ran: open addressing, enough for any kernel here.
enum { kSlots = 1 << 20 };
static unsigned long long slot_address[kSlots], slot_count[kSlots];

static void count_address(unsigned long long rip) {
  unsigned long long h = (rip * 0x9E3779B97F4A7C15ull) >> 44;
  while (slot_count[h] != 0 && slot_address[h] != rip) h = (h + 1) & (kSlots - 1);
  slot_address[h] = rip;
  ++slot_count[h];
}

// What to subtract from a run-time address to get objdump's: for a position-independent
// executable (ELF type ET_DYN) its load address, the start of its mapping at file offset 0; for
// one linked at a fixed address, nothing.
static unsigned long long load_base(pid_t pid, const char* program) {
  unsigned char header[18] = {0};
  FILE* elf = fopen(program, "rb");
  const int is_pie = elf && fread(header, 1, sizeof header, elf) == sizeof header && header[16] == 3;  // ET_DYN
  if (elf) fclose(elf);
  if (!is_pie) return 0;
  char maps[64], wanted[PATH_MAX], line[PATH_MAX + 128];
  snprintf(maps, sizeof maps, "/proc/%d/maps", (int)pid);
  if (!realpath(program, wanted)) return 0;
  FILE* f = fopen(maps, "r");
  unsigned long long base = 0;
  while (f && fgets(line, sizeof line, f)) {
    unsigned long long start, end, offset;
    char path[PATH_MAX] = "";
    if (sscanf(line, "%llx-%llx %*s %llx %*s %*s %4095s", &start, &end, &offset, path) == 4 && offset == 0 &&
        strcmp(path, wanted) == 0) {
      base = start;
      break;
    }
  }
  if (f) fclose(f);
  return base;
}

int main(int argc, char** argv) {
  const char* histogram = NULL;
  if (argc > 2 && strcmp(argv[1], "--histogram") == 0) {
    histogram = argv[2];
    argv += 2;
    argc -= 2;
  }
  if (argc < 2) {
    fprintf(stderr, "usage: %s [--histogram FILE] PROGRAM [ARGS...]\n", argv[0]);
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
    if (histogram) count_address(regs.rip);
    const long word = ptrace(PTRACE_PEEKTEXT, pid, regs.rip, 0);
    if ((word & 0xffff) == 0x050f && regs.rax == SYS_getppid) break;
  }
  printf("%llu\n", count);
  if (histogram) {
    const unsigned long long base = load_base(pid, argv[1]);
    FILE* out = fopen(histogram, "w");
    if (!out) {
      perror(histogram);
      kill(pid, SIGKILL);
      return 1;
    }
    for (int h = 0; h < kSlots; ++h)
      if (slot_count[h]) fprintf(out, "%llx %llu\n", slot_address[h] - base, slot_count[h]);
    fclose(out);
  }
  kill(pid, SIGKILL);
  return 0;
}
