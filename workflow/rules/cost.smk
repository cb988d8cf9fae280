# What a run costs (issue 31; dpnc/cost.py, docs/cost.md). Before its first job every run of the
# study, local or on a cluster, dry (-n) or not, prints one block: the DEM runs it will do by scene
# kind, their estimated CPU time and the wall time on the cores or cluster jobs it was given,
# where the costs come from, and the cheapest way to a first result. While it runs, one line
# per finished DEM job: the CPU time done and left and the finish time, the estimates of the
# runs left corrected by the runs finished (each DEM job's log ends with its measured cost).
# Both come from a log handler of the Snakemake process that plans the jobs: it sees the planned
# DAG when Snakemake logs its job stats (with -n as well, where onstart never runs) and every
# job's end (local or cluster); a cluster job's own Snakemake (exec mode remote) prints neither.
import logging

from snakemake_interface_logger_plugins.common import LogEvent

from dpnc import cost as dpnc_cost

# the grouser and track-check scenes read their bed's depth from the saved bed, not parameters
COST_BED_DEPTH_M = 1e-3 * float(config["grouser"]["bed_depth_mm"])


# the rules whose jobs run DEM scenes: run_* (one scene each) and the calibration (many)
def _is_dem_job(job):
    return job.rule.name.startswith("run_") or job.rule.name == "calibrate"


def _job_works(dag, job):
    """The scenes a DEM job runs, from its rendering job's template and parameters."""
    if job.rule.name == "calibrate":
        return dpnc_cost.calibration_works(config, CALIBRATION_TRIALS)
    render = next((dep for dep in dag.dependencies[job] if dep.rule.name.startswith("render_")), None)
    if render is None:
        return []
    precision = getattr(job.params, "precision", "double")
    return [dpnc_cost.work_from_parameters(render.params.template, render.params.parameters,
                                           COST_BED_DEPTH_M, precision)]


def _job_group(job):
    for prefix, group in (("run_fidelity_", "fidelity study"), ("run_convergence_", "convergence study")):
        if job.rule.name.startswith(prefix):
            return group
    return ""


def _dem_ancestors(dag, job, planned):
    """The planned DEM jobs ``job`` waits for (through the jobs that run no DEM)."""
    found, seen, todo = set(), set(), list(dag.dependencies[job])
    while todo:
        dep = todo.pop()
        if dep in seen:
            continue
        seen.add(dep)
        if dep in planned:
            found.add(dag.jobid(dep))
        elif not _is_dem_job(dep):
            todo.extend(dag.dependencies[dep])
    return found


def _threads(job):
    """The rule's threads (a dry run scales a job's down to its one core)."""
    declared = job.rule.resources.get("_cores")
    declared = getattr(declared, "value", declared)
    return int(declared) if isinstance(declared, int) and declared > 0 else int(job.threads)


def _slots():
    """(DEM runs at a time, on a cluster): the cores of a local run, the jobs of a cluster run;
    a dry run has its --cores or its -j."""
    cores = workflow._cores or 1
    nodes = workflow.nodes if isinstance(workflow.nodes, int) and 0 < workflow.nodes < 10**6 else None
    if workflow.dryrun:
        return max(cores, nodes or 1), False
    if workflow.local_exec:
        return cores, False
    return nodes or cores, True


class StudyCostLog(logging.Handler):
    """Prints the cost block at the first job stats and a progress line per finished DEM job."""

    def __init__(self):
        super().__init__()
        self.planned = False
        self.busy = False
        self.progress = None
        self.jobs = {}

    def emit(self, record):
        event = getattr(record, "event", None)
        if self.busy or event not in (LogEvent.RUN_INFO, LogEvent.JOB_INFO, LogEvent.JOB_FINISHED,
                                      LogEvent.JOB_ERROR):
            return
        self.busy = True
        try:
            if event == LogEvent.RUN_INFO and not self.planned:
                self.planned = True
                self.plan()
            elif self.progress is not None and event == LogEvent.JOB_INFO:
                self.progress.start(getattr(record, "jobid", None))
            elif self.progress is not None:
                finished = event == LogEvent.JOB_FINISHED
                key = getattr(record, "job_id" if finished else "jobid", None)
                job = self.jobs.get(key)
                if job is not None:
                    cpu = dpnc_cost.measured_job_cpu_s(job.log[0] if job.log else None, job.benchmark)
                    line = self.progress.finish(key, cpu, failed=not finished)
                    if line:
                        logger.info(line)
        except Exception as error:  # the estimate must never stop the study
            logger.warning(f"dpnc.cost: no cost estimate ({type(error).__name__}: {error})")
        finally:
            self.busy = False

    def plan(self):
        dag = workflow.dag
        needrun = set(dag.needrun_jobs())
        dem = [job for job in dag.jobs if _is_dem_job(job)]
        planned = {job for job in dem if job in needrun}
        works = {job: _job_works(dag, job) for job in dem}
        specs = {str(job.benchmark): works[job][0] for job in dem
                 if job.benchmark and len(works[job]) == 1 and job not in planned}
        model = dpnc_cost.load_cost_model(config, "results", specs)
        runs = []
        for job in sorted(planned, key=dag.jobid):
            job_works = works[job]
            if job.rule.name == "calibrate":
                kind = "calibration"
            else:
                kind = job_works[0].kind if job_works else job.rule.name
            runs.append(dpnc_cost.PlannedRun(
                dag.jobid(job), Path(job.log[0]).stem if job.log else job.rule.name, _job_group(job), kind,
                job_works or [dpnc_cost.SceneWork(kind, 1.0, 1.0, 0.0, 0.0)], threads=_threads(job),
                deps=_dem_ancestors(dag, job, planned)))
        runs = dpnc_cost.estimate(runs, model)
        others = [job for job in needrun if not _is_dem_job(job) and not job.is_norun]
        other_jobs = {"render": sum(job.rule.name.startswith("render_") for job in others)}
        other_jobs["analysis"] = len(others) - other_jobs["render"]
        slots, cluster = _slots()
        prefix = "snakemake --profile profiles/slurm" if cluster else None
        first = dpnc_cost.cheapest_first_result(config, model, slots, "results", prefix=prefix)
        logger.info(dpnc_cost.plan_block(runs, slots, other_jobs, first,
                                         done_before=len(dem) - len(planned), cluster=cluster))
        if not workflow.dryrun and runs:
            self.jobs = {dag.jobid(job): job for job in planned}
            self.progress = dpnc_cost.StudyProgress(runs, model, slots)


# only in the Snakemake that plans the jobs (not in a cluster job's own: exec mode remote)
if getattr(workflow.exec_mode, "name", str(workflow.exec_mode)).lower() == "default":
    logger.addHandler(StudyCostLog())
