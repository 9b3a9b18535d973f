/* LD_PRELOAD shim for the daemon's allocation test (run-alloc-tests.sh):
 * counts malloc, calloc, realloc and the aligned allocators called by the
 * process's main thread (brakecurved's fixed-step loop) inside a window of
 * loop cycles [BC_ALLOC_FROM_CYCLE, BC_ALLOC_TO_CYCLE): a cycle is one
 * absolute sleep of the main thread (lib/platform/clock.c's
 * clock_nanosleep with TIMER_ABSTIME), so the window does not depend on how
 * long start-up takes. At exit it writes "main_thread_allocations: N" and
 * "loop_cycles: N" (the sleeps seen) to the file BC_ALLOC_OUT.
 * Other threads (the DDS writer, Cyclone's own) are not counted. The real
 * allocator is glibc's __libc_* entry points, so no dlsym recursion. */
#define _GNU_SOURCE
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/syscall.h>
#include <errno.h>
#include <time.h>
#include <unistd.h>

extern void *__libc_malloc(size_t);
extern void *__libc_calloc(size_t, size_t);
extern void *__libc_realloc(void *, size_t);
extern void *__libc_memalign(size_t, size_t);

static long long from_cycle = -1, to_cycle = -1;
static volatile long long cycles;
static unsigned long count;
static pid_t main_tid;

__attribute__((constructor)) static void start(void)
{
    main_tid = getpid();
    const char *a = getenv("BC_ALLOC_FROM_CYCLE"), *b = getenv("BC_ALLOC_TO_CYCLE");
    if (a && b) {
        from_cycle = atoll(a);
        to_cycle = atoll(b);
    }
}

static int on_main_thread(void)
{
    return (pid_t)syscall(SYS_gettid) == main_tid;
}

/* The loop's sleep to its next deadline: one cycle of the main thread. */
int clock_nanosleep(clockid_t clk, int flags, const struct timespec *req, struct timespec *rem)
{
    if (flags == TIMER_ABSTIME && on_main_thread())
        cycles++;
    long r = syscall(SYS_clock_nanosleep, clk, flags, req, rem);
    return r == 0 ? 0 : errno;
}

__attribute__((destructor)) static void stop(void)
{
    const char *out = getenv("BC_ALLOC_OUT");
    if (!out)
        return;
    FILE *f = fopen(out, "w");
    if (f) {
        fprintf(f, "main_thread_allocations: %lu\nloop_cycles: %lld\n", count, cycles);
        fclose(f);
    }
}

static void note(void)
{
    if (from_cycle < 0 || !on_main_thread())
        return;
    long long c = cycles;
    if (c >= from_cycle && c < to_cycle)
        count++;
}

void *malloc(size_t n)
{
    note();
    return __libc_malloc(n);
}

void *calloc(size_t n, size_t m)
{
    note();
    return __libc_calloc(n, m);
}

void *realloc(void *p, size_t n)
{
    note();
    return __libc_realloc(p, n);
}

void *memalign(size_t a, size_t n)
{
    note();
    return __libc_memalign(a, n);
}

void *aligned_alloc(size_t a, size_t n)
{
    note();
    return __libc_memalign(a, n);
}

int posix_memalign(void **ret, size_t a, size_t n)
{
    note();
    void *p = __libc_memalign(a, n);
    if (!p)
        return 12; /* ENOMEM */
    *ret = p;
    return 0;
}
