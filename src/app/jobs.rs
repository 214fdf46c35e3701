//! Planning off the UI thread: one job at a time on a small pool that leaves a core for the UI,
//! cancellable, superseded by a newer request (the old one is cancelled and its result
//! dropped), reporting progress (simulations run, time taken).

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{channel, Receiver, TryRecvError};
use std::sync::Arc;
use std::time::Instant;

use crate::core::analysis::stable::Stability;
use crate::core::block::Block;
use crate::core::hardware::gripper::Gripper;
use crate::core::hardware::robot::Robot;
use crate::core::hooks::{Hooks, Progress};
use crate::core::ids::FacetId;
use crate::core::plan::{MatrixEntry, PlanError, PlanOptions, Planner, Route};
use crate::io::verify::{Verification, VerifyError};

/// Why a background job gave no result.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum JobError {
    /// The planner refused or failed.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// The 3D verification could not run.
    #[error(transparent)]
    Verify(#[from] VerifyError),
    /// The job's thread stopped without an answer (it panicked).
    #[error("the {0} thread stopped unexpectedly")]
    Lost(&'static str),
}

/// What to plan.
#[derive(Debug, Clone)]
pub struct PlanRequest {
    /// The part.
    pub block: Arc<Block>,
    /// Its poses.
    pub stability: Arc<Stability>,
    /// The gripper.
    pub gripper: Gripper,
    /// The arm.
    pub robot: Robot,
    /// Planner options (a given grasp line included).
    pub options: PlanOptions,
    /// Start facet.
    pub start: FacetId,
    /// Goal facet.
    pub goal: FacetId,
    /// A live preview while a parameter is dragged: the direct pivot's quick nominal plan
    /// (its nominal optimum and selection draws, no robust stage, time compression or
    /// held-out report), not a route search. The robust plan follows when the drag ends.
    pub preview: bool,
}

/// A finished job.
#[derive(Debug)]
pub struct Finished {
    /// The request's id.
    pub id: u64,
    /// The route (a direct pivot or a sequence), or why not (`Cancelled` never arrives: a
    /// cancelled job's result is dropped).
    pub result: Result<Route, JobError>,
    /// Seconds it took.
    pub seconds: f64,
}

/// The running job, as the UI sees it.
#[derive(Debug, Clone)]
pub struct Running {
    /// Its id.
    pub id: u64,
    /// Start and goal.
    pub pivot: (FacetId, FacetId),
    /// Simulations run so far.
    pub simulations: usize,
    /// Seconds since it started.
    pub seconds: f64,
}

struct Job {
    id: u64,
    pivot: (FacetId, FacetId),
    cancel: Arc<AtomicBool>,
    simulations: Arc<AtomicUsize>,
    started: Instant,
    rx: Receiver<Finished>,
}

/// A finished 3D verification.
#[derive(Debug)]
pub struct Verified {
    /// The session plan it was for (index) and the content hash it verified.
    pub plan: usize,
    /// See `plan`.
    pub hash: String,
    /// The verification, or why it could not run.
    pub result: Result<Verification, JobError>,
}

/// A finished pivot matrix.
#[derive(Debug)]
pub struct MatrixDone {
    /// Its entries (start, goal, plan or why not), or why it failed.
    pub result: Result<Vec<MatrixEntry>, JobError>,
    /// Seconds it took.
    pub seconds: f64,
}

struct MatrixJob {
    cancel: Arc<AtomicBool>,
    done: Arc<AtomicUsize>,
    total: usize,
    rx: Receiver<MatrixDone>,
}

/// Runs `work` on the pool with a planner for `request` whose hooks cancel through `cancel` and
/// count progress (the largest `count` of its reports) into `counter`; `work` gets the seconds
/// since it started as a function.
fn spawn_planner(
    pool: &rayon::ThreadPool,
    request: PlanRequest,
    cancel: Arc<AtomicBool>,
    counter: Arc<AtomicUsize>,
    count: fn(&Progress) -> usize,
    work: impl FnOnce(&Planner<'_>, &PlanRequest, &dyn Fn() -> f64) + Send + 'static,
) {
    pool.spawn(move || {
        let started = Instant::now();
        let progress = move |p: Progress| {
            counter.fetch_max(count(&p), Ordering::Relaxed);
        };
        let hooks = Hooks {
            progress: Some(&progress),
            cancel: Some(&cancel),
        };
        let r = &request;
        let planner = Planner::new(&r.block, &r.stability, &r.gripper, &r.robot, &r.options)
            .with_hooks(hooks);
        work(&planner, r, &|| started.elapsed().as_secs_f64());
    });
}

/// The planning jobs.
pub struct Jobs {
    pool: rayon::ThreadPool,
    current: Option<Job>,
    next_id: u64,
    verify: Option<(usize, Receiver<Verified>)>,
    matrix: Option<MatrixJob>,
}

impl std::fmt::Debug for Jobs {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Jobs")
            .field("threads", &self.pool.current_num_threads())
            .field("running", &self.current.as_ref().map(|j| j.id))
            .finish()
    }
}

impl Default for Jobs {
    fn default() -> Self {
        Self::new()
    }
}

impl Jobs {
    /// A pool of one thread fewer than the machine has (at least one).
    pub fn new() -> Jobs {
        let n = std::thread::available_parallelism().map_or(2, |n| n.get());
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(n.saturating_sub(1).max(1))
            .thread_name(|i| format!("pivot-plan-{i}"))
            .build()
            .expect("a thread pool");
        Jobs {
            pool,
            current: None,
            next_id: 1,
            verify: None,
            matrix: None,
        }
    }

    /// Starts planning `request`, cancelling (superseding) the running job. Returns its id.
    pub fn plan(&mut self, request: PlanRequest) -> u64 {
        self.cancel();
        let id = self.next_id;
        self.next_id += 1;
        let cancel = Arc::new(AtomicBool::new(false));
        let simulations = Arc::new(AtomicUsize::new(0));
        let (tx, rx) = channel();
        let pivot = (request.start, request.goal);
        spawn_planner(
            &self.pool,
            request,
            cancel.clone(),
            simulations.clone(),
            |p| p.simulations,
            move |planner, r, seconds| {
                let result = if r.preview {
                    planner.screen(r.start, r.goal, None).map(|p| Route {
                        facets: vec![r.start, r.goal],
                        plans: vec![p],
                        why_not_direct: None,
                        offered: None,
                        chain: None,
                    })
                } else {
                    planner.route(r.start, r.goal)
                }
                .map_err(JobError::from);
                // The receiver is gone when the job was superseded: nothing to report.
                let _ = tx.send(Finished {
                    id,
                    result,
                    seconds: seconds(),
                });
            },
        );
        self.current = Some(Job {
            id,
            pivot,
            cancel,
            simulations,
            started: Instant::now(),
            rx,
        });
        id
    }

    /// Starts the 3D verification of session plan `index` (one at a time; a newer one replaces
    /// the older, whose result is dropped).
    pub fn verify(&mut self, index: usize, file: crate::io::plan::PlanFile, block: Arc<Block>) {
        let (tx, rx) = channel();
        self.pool.spawn(move || {
            let hash = crate::io::approval::content_hash(&file);
            let settings = crate::core::replay::verify::ReplaySettings::default();
            let result =
                crate::io::verify::verify_file(&file, &block, &settings, 0).map_err(JobError::from);
            let _ = tx.send(Verified {
                plan: index,
                hash,
                result,
            });
        });
        self.verify = Some((index, rx));
    }

    /// The session plan being verified.
    pub fn verifying(&self) -> Option<usize> {
        self.verify.as_ref().map(|v| v.0)
    }

    /// A finished verification.
    pub fn poll_verify(&mut self) -> Option<Verified> {
        answer(
            &mut self.verify,
            |v| &v.1,
            |(plan, _)| Verified {
                plan,
                hash: String::new(),
                result: Err(JobError::Lost("verification")),
            },
        )
    }

    /// Plans the part's whole pivot matrix in the background (cancelling a running one).
    pub fn matrix(&mut self, request: PlanRequest) {
        self.cancel_matrix();
        let cancel = Arc::new(AtomicBool::new(false));
        let done = Arc::new(AtomicUsize::new(0));
        let total = request.stability.ordered_pairs().len();
        let (tx, rx) = channel();
        spawn_planner(
            &self.pool,
            request,
            cancel.clone(),
            done.clone(),
            |p| p.done,
            move |planner, _, seconds| {
                let result = planner.matrix().map_err(JobError::from);
                let _ = tx.send(MatrixDone {
                    result,
                    seconds: seconds(),
                });
            },
        );
        self.matrix = Some(MatrixJob {
            cancel,
            done,
            total,
            rx,
        });
    }

    /// Cancels the running matrix.
    pub fn cancel_matrix(&mut self) {
        if let Some(m) = self.matrix.take() {
            m.cancel.store(true, Ordering::Relaxed);
        }
    }

    /// The running matrix's progress: pivots done of total.
    pub fn matrix_progress(&self) -> Option<(usize, usize)> {
        self.matrix
            .as_ref()
            .map(|m| (m.done.load(Ordering::Relaxed), m.total))
    }

    /// The matrix, once planned.
    pub fn poll_matrix(&mut self) -> Option<MatrixDone> {
        answer(
            &mut self.matrix,
            |m| &m.rx,
            |_| MatrixDone {
                result: Err(JobError::Lost("matrix")),
                seconds: 0.0,
            },
        )
    }

    /// Cancels the running job (its result is dropped).
    pub fn cancel(&mut self) {
        if let Some(j) = self.current.take() {
            j.cancel.store(true, Ordering::Relaxed);
        }
    }

    /// The running job.
    pub fn running(&self) -> Option<Running> {
        self.current.as_ref().map(|j| Running {
            id: j.id,
            pivot: j.pivot,
            simulations: j.simulations.load(Ordering::Relaxed),
            seconds: j.started.elapsed().as_secs_f64(),
        })
    }

    /// The running job's result, once it has one.
    pub fn poll(&mut self) -> Option<Finished> {
        answer(
            &mut self.current,
            |j| &j.rx,
            |j| Finished {
                id: j.id,
                result: Err(JobError::Lost("planning")),
                seconds: j.started.elapsed().as_secs_f64(),
            },
        )
    }
}

/// The answer of the job in `slot` (whose channel `rx` gives), emptying the slot: `None` while
/// it runs; when its thread stopped without one (it panicked), what `lost` makes of the job,
/// rather than a wait for ever.
fn answer<J, T>(
    slot: &mut Option<J>,
    rx: impl Fn(&J) -> &Receiver<T>,
    lost: impl FnOnce(J) -> T,
) -> Option<T> {
    let got = rx(slot.as_ref()?).try_recv();
    match got {
        Ok(t) => {
            *slot = None;
            Some(t)
        }
        Err(TryRecvError::Empty) => None,
        Err(TryRecvError::Disconnected) => slot.take().map(lost),
    }
}
