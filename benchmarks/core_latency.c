/* One cache line bounced between two threads pinned to CPUs 0 and 1: the one-way latency [ns]
 * of moving a written line to the other core, the cost behind the two-thread "slow mode" of
 * docs/performance.md (sessions 8 and 9). On the project VM it was 89-320 ns within minutes.
 *
 *     gcc -O2 -pthread benchmarks/core_latency.c -o /tmp/core_latency && /tmp/core_latency
 *
 * Run it with nothing else busy: a thread that spins on a flag while the other is descheduled
 * measures the scheduler, not the caches. Not used by the tests. */
#define _GNU_SOURCE
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdio.h>
#include <time.h>

static _Atomic long flag __attribute__((aligned(64)));
static const long N = 20000;

static void pin(int cpu) {
    cpu_set_t s;
    CPU_ZERO(&s);
    CPU_SET(cpu, &s);
    pthread_setaffinity_np(pthread_self(), sizeof s, &s);
}

static void *echo(void *arg) {
    (void)arg;
    pin(1);
    for (long i = 0; i < N; i++) {
        while (atomic_load_explicit(&flag, memory_order_acquire) != 2 * i + 1) {
        }
        atomic_store_explicit(&flag, 2 * i + 2, memory_order_release);
    }
    return 0;
}

int main(void) {
    pthread_t t;
    struct timespec a, b;
    pin(0);
    pthread_create(&t, 0, echo, 0);
    clock_gettime(CLOCK_MONOTONIC, &a);
    for (long i = 0; i < N; i++) {
        atomic_store_explicit(&flag, 2 * i + 1, memory_order_release);
        while (atomic_load_explicit(&flag, memory_order_acquire) != 2 * i + 2) {
        }
    }
    clock_gettime(CLOCK_MONOTONIC, &b);
    pthread_join(t, 0);
    double ns = ((b.tv_sec - a.tv_sec) * 1e9 + (b.tv_nsec - a.tv_nsec)) / N / 2;
    printf("one-way cache-line transfer between CPU 0 and CPU 1: %.1f ns\n", ns);
    return 0;
}
