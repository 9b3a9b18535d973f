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
