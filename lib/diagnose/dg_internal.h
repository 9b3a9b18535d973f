/* Internal to lib/diagnose: the fit context shared by fitmodel.c and
 * diagnose.c. */
#ifndef BC_DIAGNOSE_DG_INTERNAL_H
#define BC_DIAGNOSE_DG_INTERNAL_H

#include "diagnose/diagnose.h"
#include "diagnose/lm.h"

/* theta: mass factor, Davis factor, one initial-speed offset per run, then
 * the parameters of each effect of the model in order. */
#define BC__DG_P_MASS 0
#define BC__DG_P_DAVIS 1
#define BC__DG_P_DV0 2

#define BC__DG_MASS_REL 0.03
#define BC__DG_DAVIS_REL 0.20
#define BC__DG_DV0_MPS 1.0
/* Gaussian priors of the nuisances: the bounds are two standard
 * deviations, so that a nuisance direction the runs cannot tell from an
 * effect stays near the nominal instead of running to a bound. */
#define BC__DG_MASS_PRIOR_SD 0.015
#define BC__DG_DAVIS_PRIOR_SD 0.10

typedef struct bc__dg_model {
    int n_effects;
    int effect[BC_DG_MAX_NAMED + 1];
} bc__dg_model;

typedef struct bc__dg_ctx {
    const bc_train *base;
    const bc_dg_run *runs;
    int n_runs;
    double dt_s;
    int active[BC_DG_MAX_RUNS]; /* runs in the fit */
    bc__dg_model model;
    int n_params;
    double lo[BC_LM_MAX_PARAMS], hi[BC_LM_MAX_PARAMS];
    int block[BC_LM_MAX_PARAMS];
    size_t off[BC_DG_MAX_RUNS], len[BC_DG_MAX_RUNS], m;
    double phi[BC_DG_NQ], sigma[BC_DG_NQ]; /* noise the residuals are whitened with */
    int noise_set;                         /* phi and sigma hold a fit's noise */
    bc_train *train;                       /* scratch: the model at theta */
    double built[BC_LM_MAX_PARAMS];        /* global parameters train was built for */
    int built_valid;
    unsigned long train_gen;            /* incremented whenever train is rebuilt */
    bc_stop_plan *plan[BC_DG_MAX_RUNS]; /* per run, for train as of plan_gen */
    unsigned long plan_gen[BC_DG_MAX_RUNS];
    /* uneven sampling (fitmodel.c): the reference step the AR coefficient
     * is given for, and per run the steps in units of it (NULL: every step
     * is the reference), with the whitening weights cached for (phi, sigma) */
    double step_s;
    double *dtr[BC_DG_MAX_RUNS];
    double *wphi[BC_DG_MAX_RUNS][2], *winv[BC_DG_MAX_RUNS][2];
    double wkey[BC_DG_MAX_RUNS][2][2];
    bc_dg_work work;
    bc_dg_sim sim[BC_DG_MAX_RUNS];
    int simulations;
} bc__dg_ctx;

int bc__dg_ctx_init(bc__dg_ctx *c, const bc_train *base, const bc_dg_run *runs, int n_runs,
                    double dt_s);
void bc__dg_ctx_free(bc__dg_ctx *c);

/* Set the model (effects) and the active runs: parameter layout, bounds and
 * residual blocks. */
void bc__dg_ctx_setup(bc__dg_ctx *c, const bc__dg_model *model, const int *active);

/* Whiten with the noise of fit (its phi and sigma per quantity). */
void bc__dg_use_noise(bc__dg_ctx *c, const bc_dg_fit *fit);

/* The effects a theta of the current model stands for. */
void bc__dg_effects_at(const bc__dg_ctx *c, const double *theta, bc_effects *ret);

/* Simulate every active run at theta (fills c->sim). */
int bc__dg_simulate_all(bc__dg_ctx *c, const double *theta);

/* Fit the current model from theta (in: start, out: best): alternating
 * LM and noise estimation. ret gets the fit, lm the last LM result. */
int bc__dg_fit(bc__dg_ctx *c, double *theta, int outer, bc_dg_fit *ret, bc_lm_result *lm);

/* theta of a fit under the current model layout (effects of the model from
 * fit->effects). */
void bc__dg_theta_from_fit(const bc__dg_ctx *c, const bc_dg_fit *fit, double *theta);

/* The whitened residuals at theta with the context's noise (layout of
 * c->off / c->len; a sample not measured gives 0). */
int bc__dg_whitened(bc__dg_ctx *c, const double *theta, double *ret_r);

/* The smallest innovation deviation of quantity q the noise model admits
 * (what a sensor resolves). */
double bc__dg_sigma_floor(int q);

/* Regularised upper incomplete gamma function Q(a, x). */
double bc__dg_gamma_q(double a, double x);

/* Ljung-Box whiteness of the final model's innovations at theta (model
 * and noise set up in c) into res->adequacy_run[] and res->adequacy
 * (statistic, dof, p-value; `structured` and `segments` are decided by
 * the caller). */
int bc__dg_adequacy(bc__dg_ctx *c, const double *theta, const bc_dg_fit *fit, bc_dg_result *res);

/* Discovery (discover.c) on the final model's simulations of the runs. */
int bc__dg_discover(const bc_train *final_train, const bc_dg_run *runs, int n_runs,
                    const bc_dg_sim *sim, bc_dg_discovery *ret);

/* The discovered relative deviation at driver value x (held beyond the
 * knots). */
double bc__dg_discovery_at(const bc_dg_discovery *d, double x);

/* Cost of theta with the context's noise (no fit). */
int bc__dg_cost(bc__dg_ctx *c, const double *theta, double *ret);

#endif
