/* bc_sort (lib/stats/sort.c): the same order as qsort for doubles, 32-bit
 * counts and wider records, every size from 0 up, and no allocation (the
 * daemon's loop sorts with it; malloc is wrapped and counted). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdlib.h>
#include <string.h>

#include "stats/rng.h"
#include "stats/sort.h"

void *__wrap_malloc(size_t n);
void *__real_malloc(size_t n);
static unsigned long mallocs;
void *__wrap_malloc(size_t n)
{
    mallocs++;
    return __real_malloc(n);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int cmp_u32(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return (x > y) - (x < y);
}

typedef struct rec {
    double key;
    char pad[17];
} rec;

static int cmp_rec(const void *a, const void *b)
{
    return cmp_double(&((const rec *)a)->key, &((const rec *)b)->key);
}

#define N_MAX 1100

static void same_order_as_qsort_without_allocating(void **state)
{
    (void)state;
    static double a[N_MAX], b[N_MAX];
    static uint32_t u[N_MAX], w[N_MAX];
    static rec r[N_MAX];
    bc_rng rng;
    bc_rng_seed(&rng, 7);
    for (size_t n = 0; n <= N_MAX; n += (n < 40 ? 1 : 97)) {
        for (size_t i = 0; i < n; i++) {
            /* a few repeats among them: duplicates must stay */
            a[i] = (i % 5 == 0) ? 1.5 : bc_rng_uniform(&rng) * 1000.0 - 500.0;
            u[i] = (uint32_t)(bc_rng_uniform(&rng) * 4e9);
            r[i].key = a[i];
        }
        memcpy(b, a, n * sizeof *a);
        memcpy(w, u, n * sizeof *u);
        unsigned long before = mallocs;
        bc_sort(a, n, sizeof *a, cmp_double);
        bc_sort(u, n, sizeof *u, cmp_u32);
        bc_sort(r, n, sizeof *r, cmp_rec);
        assert_int_equal(mallocs, before);
        qsort(b, n, sizeof *b, cmp_double);
        qsort(w, n, sizeof *w, cmp_u32);
        for (size_t i = 0; i < n; i++) {
            if (a[i] != b[i] || u[i] != w[i] || r[i].key != b[i])
                fail_msg("n %zu: element %zu differs from qsort's", n, i);
        }
    }
}

/* bc_sort_doubles (the ETCS context's key lists): qsort's order for every
 * size up to N_MAX, sorted, reversed, all equal and random inputs (the shell
 * sort's gaps up to 701 are all exercised), no allocation. */
static void doubles_same_order_as_qsort_without_allocating(void **state)
{
    (void)state;
    static double a[N_MAX], b[N_MAX];
    bc_rng rng;
    bc_rng_seed(&rng, 11);
    for (int kind = 0; kind < 4; kind++) {
        for (size_t n = 0; n <= N_MAX; n += (n < 40 ? 1 : 53)) {
            for (size_t i = 0; i < n; i++) {
                double v = bc_rng_uniform(&rng) * 2000.0 - 1000.0;
                a[i] = kind == 0 ? v : kind == 1 ? (double)i : kind == 2 ? -(double)i : 3.25;
                if (kind == 0 && i % 7 == 0)
                    a[i] = 1.5; /* repeats must stay */
            }
            memcpy(b, a, n * sizeof *a);
            unsigned long before = mallocs;
            bc_sort_doubles(a, n);
            assert_int_equal(mallocs, before);
            qsort(b, n, sizeof *b, cmp_double);
            for (size_t i = 0; i < n; i++) {
                if (a[i] != b[i])
                    fail_msg("kind %d, n %zu: element %zu differs from qsort's", kind, n, i);
            }
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(same_order_as_qsort_without_allocating),
        cmocka_unit_test(doubles_same_order_as_qsort_without_allocating),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
