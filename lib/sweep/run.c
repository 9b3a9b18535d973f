/* Sweep rides on POSIX threads, tables written in ride order (run.h). */
#include "sweep/run.h"

#include <errno.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <zstd.h>

long bc_sweep_job_block(const bc_sweep_job *job)
{
    return job->sample_every_steps > 0 ? 1 : 16;
}

/* One block's output: per table the bytes to write (compressed or not) and
 * its row count. */
typedef struct slot {
    int ready;
    bc_sbuf bytes[BC_TABLES];
    long long rows[BC_TABLES];
} slot;

typedef struct shared {
    bc_sweep_job *job;
    long long n_blocks, block;
    int window;
    slot *slots;
    pthread_mutex_t mu;
    pthread_cond_t cond_ready, cond_space;
    long long next_block; /* next block to take */
    long long written;    /* blocks written */
    int failed;           /* a worker failed: the others stop */
    int error;            /* its code */
} shared;

/* The rows of one ride into text[]: its events as they close, its series
 * every sample_every steps (step 0 included), its summary at the end. */
static int ride_rows(const bc_sweep_job *job, long long ride, bc_sweep_ride *r,
                     bc_sweep_sample *sample, bc_sbuf *text, long long *rows)
{
    bc_sweep_ride_input in;
    bc_sweep_grid_ride(job->grid, ride, &in);
    if (bc_sweep_ride_init(r, job->cfg, job->profile, job->pool, &in, job->seed) < 0)
        return -EINVAL;
    const long every = job->sample_every_steps;
    const long n_steps = bc_sweep_ride_steps(r);
    long n_events = 0, last_sampled = -1;
    bc_sweep_event ev;
    for (;;) {
        long step = bc_sweep_ride_step(r);
        if (every > 0 && step % every == 0 && step != last_sampled) {
            bc_sweep_ride_sample(r, sample);
            bc_table_series_row(&text[BC_TABLE_SERIES], ride, &in, sample);
            rows[BC_TABLE_SERIES]++;
            last_sampled = step;
        }
        if (step >= n_steps)
            break;
        long until = n_steps;
        if (every > 0) {
            long next = (step / every + 1) * every;
            until = next < n_steps ? next : n_steps;
        }
        if (bc_sweep_ride_advance(r, until - step, &ev) == 1) {
            bc_table_event_row(&text[BC_TABLE_EVENTS], ride, ++n_events, &in, &ev);
            rows[BC_TABLE_EVENTS]++;
        }
    }
    bc_sweep_summary s;
    int has_open = 0;
    bc_sweep_ride_summary(r, &s, &ev, &has_open);
    if (has_open) {
        bc_table_event_row(&text[BC_TABLE_EVENTS], ride, ++n_events, &in, &ev);
        rows[BC_TABLE_EVENTS]++;
    }
    bc_table_ride_row(&text[BC_TABLE_RIDES], ride, &in, (double)n_steps * job->cfg->dt_s, &s);
    rows[BC_TABLE_RIDES]++;
    return 0;
}

/* Text to the bytes to write: one zstd frame, or the text itself. */
static int encode(const bc_sweep_job *job, ZSTD_CCtx *cctx, const bc_sbuf *text, bc_sbuf *out)
{
    out->len = 0;
    if (text->len == 0)
        return 0;
    if (job->zstd_level == 0) {
        if (bc_sbuf_reserve(out, text->len) < 0)
            return -ENOMEM;
        memcpy(out->data, text->data, text->len);
        out->len = text->len;
        return 0;
    }
    size_t bound = ZSTD_compressBound(text->len);
    if (bc_sbuf_reserve(out, bound) < 0)
        return -ENOMEM;
    size_t n = ZSTD_compressCCtx(cctx, out->data, out->cap, text->data, text->len, job->zstd_level);
    if (ZSTD_isError(n))
        return -EIO;
    out->len = n;
    return 0;
}

typedef struct worker {
    shared *sh;
    bc_sweep_ride *ride;
    bc_sweep_sample sample;
    bc_sbuf text[BC_TABLES];
    ZSTD_CCtx *cctx;
} worker;

static int do_block(worker *w, long long b, slot *s)
{
    const bc_sweep_job *job = w->sh->job;
    long long lo = job->first + b * w->sh->block;
    long long hi = lo + w->sh->block;
    if (hi > job->first + job->n)
        hi = job->first + job->n;
    for (int t = 0; t < BC_TABLES; t++) {
        w->text[t].len = 0;
        s->rows[t] = 0;
    }
    for (long long ride = lo; ride < hi; ride++) {
        int rc = ride_rows(job, ride, w->ride, &w->sample, w->text, s->rows);
        if (rc < 0)
            return rc;
    }
    for (int t = 0; t < BC_TABLES; t++) {
        if (w->text[t].failed)
            return -ENOMEM;
        int rc = encode(job, w->cctx, &w->text[t], &s->bytes[t]);
        if (rc < 0)
            return rc;
    }
    return 0;
}

static void *work(void *arg)
{
    worker *w = arg;
    shared *sh = w->sh;
    for (;;) {
        pthread_mutex_lock(&sh->mu);
        while (!sh->failed && sh->next_block < sh->n_blocks &&
               sh->next_block - sh->written >= sh->window)
            pthread_cond_wait(&sh->cond_space, &sh->mu);
        if (sh->failed || sh->next_block >= sh->n_blocks) {
            pthread_mutex_unlock(&sh->mu);
            return NULL;
        }
        long long b = sh->next_block++;
        pthread_mutex_unlock(&sh->mu);
        slot *s = &sh->slots[b % sh->window];
        int rc = do_block(w, b, s);
        pthread_mutex_lock(&sh->mu);
        if (rc < 0 && !sh->failed) {
            sh->failed = 1;
            sh->error = rc;
        }
        s->ready = 1;
        pthread_cond_broadcast(&sh->cond_ready);
        pthread_cond_broadcast(&sh->cond_space);
        pthread_mutex_unlock(&sh->mu);
        if (rc < 0)
            return NULL;
    }
}

static int write_all(bc_sweep_job *job, int t, const char *data, size_t len)
{
    if (len == 0)
        return 0;
    if (fwrite(data, 1, len, job->out[t]) != len)
        return -EIO;
    job->bytes[t] += len;
    return 0;
}

static int write_headers(bc_sweep_job *job)
{
    ZSTD_CCtx *cctx = ZSTD_createCCtx();
    bc_sbuf text = {0}, bytes = {0};
    int rc = cctx ? 0 : -ENOMEM;
    for (int t = 0; t < BC_TABLES && rc == 0; t++) {
        if (!job->out[t])
            continue;
        text.len = 0;
        bc_table_header((bc_table_id)t, &text);
        rc = text.failed ? -ENOMEM : encode(job, cctx, &text, &bytes);
        if (rc == 0)
            rc = write_all(job, t, bytes.data, bytes.len);
    }
    bc_sbuf_free(&text);
    bc_sbuf_free(&bytes);
    ZSTD_freeCCtx(cctx);
    return rc;
}

static void set_err(char *err, size_t errlen, int rc)
{
    if (!err || errlen == 0)
        return;
    snprintf(err, errlen, "%s",
             rc == -ENOMEM   ? "out of memory"
             : rc == -EIO    ? "writing the tables failed (disk full or compression error)"
             : rc == -EINVAL ? "a ride could not be set up (bad configuration)"
                             : "thread creation failed");
}

int bc_sweep_job_run(bc_sweep_job *job, char *err, size_t errlen)
{
    if (!job || !job->cfg || !job->profile || !job->pool || !job->grid || job->n < 0 ||
        job->first < 0 || job->first + job->n > job->grid->n_rides || job->n_threads < 1 ||
        job->n_threads > BC_SWEEP_MAX_THREADS || job->zstd_level < 0 || job->zstd_level > 19 ||
        !job->out[BC_TABLE_RIDES] || !job->out[BC_TABLE_EVENTS] ||
        (job->sample_every_steps > 0 && !job->out[BC_TABLE_SERIES])) {
        set_err(err, errlen, -EINVAL);
        return -EINVAL;
    }
    if (job->sample_every_steps <= 0)
        job->out[BC_TABLE_SERIES] = NULL;
    memset(job->rows, 0, sizeof job->rows);
    memset(job->bytes, 0, sizeof job->bytes);
    int rc = write_headers(job);
    if (rc < 0) {
        set_err(err, errlen, rc);
        return rc;
    }
    shared sh = {.job = job, .block = bc_sweep_job_block(job)};
    sh.n_blocks = (job->n + sh.block - 1) / sh.block;
    int nt = job->n_threads;
    if (nt > sh.n_blocks)
        nt = sh.n_blocks > 0 ? (int)sh.n_blocks : 1;
    sh.window = 4 * nt;
    sh.slots = calloc((size_t)sh.window, sizeof *sh.slots);
    worker *ws = calloc((size_t)nt, sizeof *ws);
    pthread_t *tid = calloc((size_t)nt, sizeof *tid);
    int started = 0;
    rc = (sh.slots && ws && tid) ? 0 : -ENOMEM;
    pthread_mutex_init(&sh.mu, NULL);
    pthread_cond_init(&sh.cond_ready, NULL);
    pthread_cond_init(&sh.cond_space, NULL);
    for (int k = 0; k < nt && rc == 0; k++) {
        ws[k].sh = &sh;
        ws[k].ride = malloc(sizeof *ws[k].ride);
        ws[k].cctx = ZSTD_createCCtx();
        if (!ws[k].ride || !ws[k].cctx)
            rc = -ENOMEM;
    }
    for (int k = 0; k < nt && rc == 0; k++) {
        if (pthread_create(&tid[k], NULL, work, &ws[k]) != 0)
            rc = -EAGAIN;
        else
            started++;
    }
    if (rc < 0) {
        pthread_mutex_lock(&sh.mu);
        sh.failed = 1;
        pthread_cond_broadcast(&sh.cond_space);
        pthread_mutex_unlock(&sh.mu);
    }
    /* the writer: blocks in order */
    for (long long b = 0; b < sh.n_blocks && rc == 0; b++) {
        slot *s = &sh.slots[b % sh.window];
        pthread_mutex_lock(&sh.mu);
        while (!s->ready && !sh.failed)
            pthread_cond_wait(&sh.cond_ready, &sh.mu);
        if (sh.failed)
            rc = sh.error;
        pthread_mutex_unlock(&sh.mu);
        for (int t = 0; t < BC_TABLES && rc == 0; t++) {
            if (!job->out[t])
                continue;
            rc = write_all(job, t, s->bytes[t].data, s->bytes[t].len);
            job->rows[t] += s->rows[t];
        }
        pthread_mutex_lock(&sh.mu);
        s->ready = 0;
        sh.written = b + 1;
        if (rc < 0 && !sh.failed) {
            sh.failed = 1;
            sh.error = rc;
        }
        pthread_cond_broadcast(&sh.cond_space);
        pthread_mutex_unlock(&sh.mu);
        if (rc == 0 && job->progress) {
            long long done = (b + 1) * sh.block;
            job->progress(job->progress_ctx, done < job->n ? done : job->n, job->n);
        }
    }
    for (int k = 0; k < started; k++)
        pthread_join(tid[k], NULL);
    for (int k = 0; ws && k < nt; k++) {
        free(ws[k].ride);
        ZSTD_freeCCtx(ws[k].cctx);
        for (int t = 0; t < BC_TABLES; t++)
            bc_sbuf_free(&ws[k].text[t]);
    }
    for (int i = 0; sh.slots && i < sh.window; i++)
        for (int t = 0; t < BC_TABLES; t++)
            bc_sbuf_free(&sh.slots[i].bytes[t]);
    pthread_cond_destroy(&sh.cond_space);
    pthread_cond_destroy(&sh.cond_ready);
    pthread_mutex_destroy(&sh.mu);
    free(tid);
    free(ws);
    free(sh.slots);
    if (rc < 0)
        set_err(err, errlen, rc);
    return rc;
}
