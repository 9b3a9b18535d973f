/* An in-place sort that never allocates: for code that must not call
 * malloc after start-up (the daemon's loop). glibc's qsort is a merge sort
 * that mallocs a buffer for arrays of 1 kB and more. */
#ifndef BC_STATS_SORT_H
#define BC_STATS_SORT_H

#include <stddef.h>

/* Sort n elements of size bytes at base in ascending order of cmp (qsort's
 * contract), by heap sort: O(n log n), not stable, no allocation. */
void bc_sort(void *base, size_t n, size_t size, int (*cmp)(const void *, const void *));

/* Sort n doubles at x in ascending order, in place, without allocation and
 * without a comparison call per step (shell sort, Ciura's gaps): for the
 * short key lists of an ETCS context (tens to a few hundred keys). NaN
 * elements end in unspecified places. */
void bc_sort_doubles(double *x, size_t n);

#endif
