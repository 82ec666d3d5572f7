/* FMI 2.0 co-simulation wrapper around the firmware core (damperctl fmu, docs/FMU.md).
 *
 * The FMU steps the same fw_app_t as damperctl-fw: supervisor (plausibility range, NaN, recovery)
 * plus the design's controller (firmware/core), with the generated gains of one design
 * (fmu_design.h, written by `damperctl fmu`, includes <design>_gains.h). One doStep is one
 * firmware period: communicationStepSize must be FW_DT_S.
 *
 * Timing: a sample-and-hold controller whose outputs are always the firmware's latest command.
 *   Setting the measurements (fmi2SetReal) takes a new sample y[k] at the current communication
 *   point t_k; reading the outputs then gives the command the firmware sends for it (direct
 *   feedthrough, computed on a copy of the state), and fmi2DoStep(t_k, dt) commits that step.
 *   After doStep the outputs hold that command over [t_k, t_k + dt] until the next sample is set
 *   (so a master that reads after doStep, as fmpy's simulate_fmu does, sees at t_k + dt the
 *   command for y[k]). A doStep without new inputs samples the held ones (as the firmware would
 *   answer a repeated value with a new seq).
 * Value references (modelDescription.xml names them from the plant file's signal roles):
 *   Real  0 .. ny-1             measurement y[i] (inputs, SI units of the plant's sensors)
 *   Real  FMU_VR_FORCE + i      force[i] [N] (actuator force, or f_c of an MR damper)
 *   Real  FMU_VR_VOLTAGE + i    voltage[i] [V] (MR damper; 0 for force actuators)
 *   Integer FMU_VR_MODE         command mode (0 control, 1 passive, 2 failsafe)
 *   Integer FMU_VR_FAULT        supervisor fault bits of the latest fault (FW_FAULT_*)
 * The FMI headers come from the importing tool (damperctl fmu builds with fmpy's copies). */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fmu_design.h"
#include "fw_app.h"

#define FMU_VR_FORCE 100u
#define FMU_VR_VOLTAGE 200u
#define FMU_VR_MODE 300u
#define FMU_VR_FAULT 301u
#define FMU_DT_REL_TOL 1e-6

typedef struct {
    fmi2CallbackFunctions cb;
    fmi2String name;
    fmi2Boolean logging;
    fw_app_t app;       /* committed firmware state (after the last doStep) */
    fw_app_t preview;   /* app after the pending sample */
    fw_command_t cmd;   /* the outputs: answer to the pending sample, else the last committed */
    int preview_valid;  /* preview and cmd answer the current inputs as sample seq */
    int inputs_set;     /* fmi2SetReal since the last doStep: the outputs answer the new sample */
    float y[FW_MAX_NY]; /* [SI] measurements, float32 as on LCM */
    double time;        /* [s] current communication point */
    int64_t seq;        /* seq of the pending sample */
    int init_ok;        /* fw_app_init accepted the gains */
} fmu_t;

static void log_msg(fmu_t *m, fmi2Status st, const char *category, const char *msg)
{
    if (m != NULL && m->cb.logger != NULL && (m->logging || st != fmi2OK)) {
        m->cb.logger(m->cb.componentEnvironment, m->name, st, category, "%s", msg);
    }
}

static void reset_instance(fmu_t *m)
{
    unsigned i;
    m->init_ok = fw_app_init(&m->app, &FMU_GAINS) ? 1 : 0;
    memset(&m->cmd, 0, sizeof(m->cmd));
    m->preview_valid = 0;
    m->inputs_set = 0;
    for (i = 0; i < FW_MAX_NY; i++) {
        m->y[i] = 0.0f;
    }
    m->time = 0.0;
    m->seq = 0;
}

/* The firmware's answer to the sample (y, seq) on a copy of the state. */
static void compute_preview(fmu_t *m)
{
    fw_sample_t s;
    unsigned i;
    if (m->preview_valid) {
        return;
    }
    memset(&s, 0, sizeof(s));
    s.utime = (int64_t)llround(m->time * 1e6);
    s.seq = m->seq;
    s.n_y = (int8_t)FMU_GAINS.ny;
    for (i = 0; i < FW_MAX_NY; i++) {
        s.y[i] = (i < FMU_GAINS.ny) ? m->y[i] : 0.0f;
    }
    m->preview = m->app;
    (void)fw_app_on_sample(&m->preview, &s, &m->cmd); /* seq increases: always accepted */
    m->preview_valid = 1;
}

/* ---- common functions ------------------------------------------------------------------- */

const char *fmi2GetTypesPlatform(void)
{
    return fmi2TypesPlatform;
}

const char *fmi2GetVersion(void)
{
    return fmi2Version;
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    (void)nCategories;
    (void)categories;
    ((fmu_t *)c)->logging = loggingOn;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn)
{
    fmu_t *m;
    (void)fmuResourceLocation;
    (void)visible;
    if (functions == NULL || functions->allocateMemory == NULL || functions->freeMemory == NULL) {
        return NULL;
    }
    if (fmuType != fmi2CoSimulation || fmuGUID == NULL || strcmp(fmuGUID, FMU_GUID) != 0) {
        if (functions->logger != NULL) {
            functions->logger(
                functions->componentEnvironment, instanceName, fmi2Error, "error", "%s",
                fmuType != fmi2CoSimulation ? "only co-simulation is supported"
                                            : "GUID does not match this FMU's " FMU_GUID);
        }
        return NULL;
    }
    m = (fmu_t *)functions->allocateMemory(1, sizeof(fmu_t));
    if (m == NULL) {
        return NULL;
    }
    memset(m, 0, sizeof(*m));
    m->cb = *functions;
    m->name = instanceName;
    m->logging = loggingOn;
    reset_instance(m);
    if (!m->init_ok) {
        log_msg(m, fmi2Error, "error", fw_app_check_gains(&FMU_GAINS));
        functions->freeMemory(m);
        return NULL;
    }
    return m;
}

void fmi2FreeInstance(fmi2Component c)
{
    fmu_t *m = (fmu_t *)c;
    if (m != NULL) {
        m->cb.freeMemory(m);
    }
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    ((fmu_t *)c)->time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    (void)c;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    (void)c;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    (void)c;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c)
{
    reset_instance((fmu_t *)c);
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    fmu_t *m = (fmu_t *)c;
    size_t k;
    if (m->inputs_set) {
        compute_preview(m);
    }
    for (k = 0; k < nvr; k++) {
        const fmi2ValueReference r = vr[k];
        if (r < FMU_GAINS.ny) {
            value[k] = (fmi2Real)m->y[r];
        } else if (r >= FMU_VR_FORCE && r < FMU_VR_FORCE + FMU_GAINS.nu) {
            value[k] = (fmi2Real)m->cmd.force[r - FMU_VR_FORCE];
        } else if (r >= FMU_VR_VOLTAGE && r < FMU_VR_VOLTAGE + FMU_GAINS.nu) {
            value[k] = (fmi2Real)m->cmd.voltage[r - FMU_VR_VOLTAGE];
        } else {
            log_msg(m, fmi2Error, "error", "fmi2GetReal: unknown value reference");
            return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Integer value[])
{
    fmu_t *m = (fmu_t *)c;
    size_t k;
    if (m->inputs_set) {
        compute_preview(m);
    }
    for (k = 0; k < nvr; k++) {
        if (vr[k] == FMU_VR_MODE) {
            value[k] = (fmi2Integer)m->cmd.mode;
        } else if (vr[k] == FMU_VR_FAULT) {
            value[k] = (fmi2Integer)(m->preview_valid ? m->preview.supervisor.fault_reason
                                                      : m->app.supervisor.fault_reason);
        } else {
            log_msg(m, fmi2Error, "error", "fmi2GetInteger: unknown value reference");
            return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Boolean value[])
{
    (void)vr;
    (void)value;
    if (nvr == 0) {
        return fmi2OK;
    }
    log_msg((fmu_t *)c, fmi2Error, "error", "fmi2GetBoolean: no Boolean variables");
    return fmi2Error;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[])
{
    (void)vr;
    (void)value;
    if (nvr == 0) {
        return fmi2OK;
    }
    log_msg((fmu_t *)c, fmi2Error, "error", "fmi2GetString: no String variables");
    return fmi2Error;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[])
{
    fmu_t *m = (fmu_t *)c;
    size_t k;
    for (k = 0; k < nvr; k++) {
        if (vr[k] >= FMU_GAINS.ny) {
            log_msg(m, fmi2Error, "error", "fmi2SetReal: only the measurements are inputs");
            return fmi2Error;
        }
        m->y[vr[k]] = (float)value[k]; /* float32, as the SENSORS message carries it */
        m->preview_valid = 0;
        m->inputs_set = 1;
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[])
{
    (void)vr;
    (void)value;
    if (nvr == 0) {
        return fmi2OK;
    }
    log_msg((fmu_t *)c, fmi2Error, "error", "fmi2SetInteger: no Integer inputs");
    return fmi2Error;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[])
{
    (void)vr;
    (void)value;
    if (nvr == 0) {
        return fmi2OK;
    }
    log_msg((fmu_t *)c, fmi2Error, "error", "fmi2SetBoolean: no Boolean variables");
    return fmi2Error;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[])
{
    (void)vr;
    (void)value;
    if (nvr == 0) {
        return fmi2OK;
    }
    log_msg((fmu_t *)c, fmi2Error, "error", "fmi2SetString: no String variables");
    return fmi2Error;
}

static fmi2Status unsupported(fmi2Component c, const char *what)
{
    log_msg((fmu_t *)c, fmi2Error, "error", what);
    return fmi2Error;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    (void)FMUstate;
    return unsupported(c, "fmi2GetFMUstate: not supported");
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    (void)FMUstate;
    return unsupported(c, "fmi2SetFMUstate: not supported");
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    (void)FMUstate;
    return unsupported(c, "fmi2FreeFMUstate: not supported");
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size)
{
    (void)FMUstate;
    (void)size;
    return unsupported(c, "fmi2SerializedFMUstateSize: not supported");
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[],
                                 size_t size)
{
    (void)FMUstate;
    (void)serializedState;
    (void)size;
    return unsupported(c, "fmi2SerializeFMUstate: not supported");
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate)
{
    (void)serializedState;
    (void)size;
    (void)FMUstate;
    return unsupported(c, "fmi2DeSerializeFMUstate: not supported");
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                        size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[])
{
    (void)vUnknown_ref;
    (void)nUnknown;
    (void)vKnown_ref;
    (void)nKnown;
    (void)dvKnown;
    (void)dvUnknown;
    return unsupported(c, "fmi2GetDirectionalDerivative: not supported");
}

/* ---- co-simulation ------------------------------------------------------------------------ */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return unsupported(c, "fmi2SetRealInputDerivatives: not supported (sampled inputs)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return unsupported(c, "fmi2GetRealOutputDerivatives: not supported (piecewise constant)");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    fmu_t *m = (fmu_t *)c;
    const double dt = (double)FW_DT_S;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (fabs(communicationStepSize - dt) > FMU_DT_REL_TOL * dt) {
        log_msg(m, fmi2Error, "error",
                "fmi2DoStep: communicationStepSize must be the firmware period (FW_DT_S)");
        return fmi2Error;
    }
    m->time = currentCommunicationPoint;
    compute_preview(m); /* no-op when the outputs were read after the last input */
    m->app = m->preview;
    m->time = currentCommunicationPoint + communicationStepSize;
    m->seq++;
    m->preview_valid = 0; /* cmd keeps the committed command until new inputs are set */
    m->inputs_set = 0;
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    return unsupported(c, "fmi2CancelStep: not supported");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    (void)s;
    (void)value;
    return unsupported(c, "fmi2GetStatus: not supported");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    (void)s;
    (void)value;
    return unsupported(c, "fmi2GetRealStatus: not supported");
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    (void)s;
    (void)value;
    return unsupported(c, "fmi2GetIntegerStatus: not supported");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    (void)s;
    (void)value;
    return unsupported(c, "fmi2GetBooleanStatus: not supported");
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    (void)s;
    (void)value;
    return unsupported(c, "fmi2GetStringStatus: not supported");
}
