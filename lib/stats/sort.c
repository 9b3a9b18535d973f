/* Heap sort without allocation (sort.h). */
#include "stats/sort.h"

static void swap(unsigned char *a, unsigned char *b, size_t size)
{
    for (size_t k = 0; k < size; k++) {
        unsigned char t = a[k];
        a[k] = b[k];
        b[k] = t;
    }
}

/* Let element i sink into the max-heap of the first n elements. */
static void sift_down(unsigned char *x, size_t i, size_t n, size_t size,
                      int (*cmp)(const void *, const void *))
{
    for (;;) {
        size_t big = i, l = 2 * i + 1, r = l + 1;
        if (l < n && cmp(x + l * size, x + big * size) > 0)
            big = l;
        if (r < n && cmp(x + r * size, x + big * size) > 0)
            big = r;
        if (big == i)
            return;
        swap(x + i * size, x + big * size, size);
        i = big;
    }
}

void bc_sort(void *base, size_t n, size_t size, int (*cmp)(const void *, const void *))
{
    unsigned char *x = base;
    if (n < 2 || size == 0)
        return;
    for (size_t i = n / 2; i-- > 0;)
        sift_down(x, i, n, size, cmp);
    for (size_t end = n - 1; end > 0; end--) {
        swap(x, x + end * size, size);
        sift_down(x, 0, end, size, cmp);
    }
}

void bc_sort_doubles(double *x, size_t n)
{
    /* Ciura's gap sequence, extended by x 2.25 beyond 701 */
    static const size_t gaps[] = {8660, 3849, 1750, 701, 301, 132, 57, 23, 10, 4, 1};
    for (size_t g = 0; g < sizeof gaps / sizeof gaps[0]; g++) {
        size_t gap = gaps[g];
        if (gap >= n)
            continue;
        for (size_t i = gap; i < n; i++) {
            double v = x[i];
            size_t j = i;
            for (; j >= gap && x[j - gap] > v; j -= gap)
                x[j] = x[j - gap];
            x[j] = v;
        }
    }
}
