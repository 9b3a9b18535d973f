/* The real-time helpers of the daemon's start-up (docs/platform.md):
 * memory locking and SCHED_FIFO. Linux-only. None of them prints or aborts;
 * each reports through its return code. */
#ifndef BC_PLATFORM_RT_H
#define BC_PLATFORM_RT_H

/* mlockall(MCL_CURRENT | MCL_FUTURE): keep the daemon's pages resident so
 * a cycle never waits on a page fault. Never aborts.
 * Returns 0, -EPERM (not permitted: no CAP_IPC_LOCK), -ENOMEM (over
 * RLIMIT_MEMLOCK) or another negative errno. Describe with
 * bc_rt_strerror(). */
int bc_rt_lock_memory(void);

/* Switch the calling thread to SCHED_FIFO at `priority` (Linux: 1..99,
 * checked against sched_get_priority_min/max). Never aborts.
 * Returns 0, -EINVAL (priority out of range), -EPERM (not permitted: no
 * CAP_SYS_NICE and RLIMIT_RTPRIO too low) or another negative errno. */
int bc_rt_set_fifo(int priority);

/* A short constant text for a bc_rt_* return code: "ok", "not permitted",
 * "over the locked-memory limit", "invalid priority", "failed". */
const char *bc_rt_strerror(int rc);

#endif
