/* Real-time start-up helpers (rt.h). Linux-specific: SCHED_FIFO,
 * mlockall. */
#define _GNU_SOURCE
#include "platform/rt.h"

#include <errno.h>
#include <sched.h>
#include <sys/mman.h>

int bc_rt_lock_memory(void)
{
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
        return -errno;
    return 0;
}

int bc_rt_set_fifo(int priority)
{
    int lo = sched_get_priority_min(SCHED_FIFO);
    int hi = sched_get_priority_max(SCHED_FIFO);
    if (lo < 0 || hi < 0)
        return -errno;
    if (priority < lo || priority > hi)
        return -EINVAL;
    struct sched_param sp = {.sched_priority = priority};
    /* pid 0: on Linux the calling thread only. SCHED_RESET_ON_FORK keeps
     * helper processes the daemon may spawn out of the real-time class. */
    if (sched_setscheduler(0, SCHED_FIFO | SCHED_RESET_ON_FORK, &sp) != 0)
        return -errno;
    return 0;
}

const char *bc_rt_strerror(int rc)
{
    switch (rc) {
    case 0:
        return "ok";
    case -EPERM:
        return "not permitted";
    case -ENOMEM:
        return "over the locked-memory limit";
    case -EINVAL:
        return "invalid priority";
    default:
        return "failed";
    }
}
