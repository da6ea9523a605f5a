#include "gpu/solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <future>
#include <tuple>

#include "core/errors.h"
#include "core/free_memory.h"
#include "gpu/engine.h"

namespace rb::gpu {
namespace {

// Bounded: now + inf (or any span past the clock's range) overflows the time point, and the
// wait would never end. NaN waits not at all.
std::chrono::steady_clock::time_point deadline(double timeout_s) {
    const double span = std::isnan(timeout_s) ? 0.0 : std::clamp(timeout_s, 0.0, 1e7);
    return std::chrono::steady_clock::now() +
           std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(span));
}

}  // namespace

GpuInfo query_gpu_info() {
    static std::once_flag once;
    static GpuInfo info;
    static std::exception_ptr error;
    std::call_once(once, [] {
        std::thread t([] {
            try {
                EglContext ctx;
                info = ctx.info();
            } catch (...) {
                error = std::current_exception();
            }
        });
        t.join();
    });
    if (error) std::rethrow_exception(error);
    return info;
}

Solver::Solver(Scene scene, Settings settings, bool background_setup)
    : m_scene(std::move(scene)), m_settings(settings) {
    m_settings.validate();
    m_progress.setting_up = true;
    m_thread = std::thread([this] { worker_loop(); });
    if (background_setup) {
        submit([this] {
            try {
                set_up();
            } catch (const std::exception& e) {
                m_setup_error = std::current_exception();
                m_engine.reset();
                m_context.reset();
                record_error(e);
            }
            std::lock_guard<std::mutex> lock(m_mutex);
            m_progress.setting_up = false;
            m_cv.notify_all();
        }, false);
        return;
    }
    try {
        submit([this] { set_up(); }, true);
    } catch (...) {
        submit([this] {
            m_engine.reset();
            m_context.reset();
        }, true);
        {
            std::lock_guard<std::mutex> lock(m_mutex);
            m_quit = true;
        }
        m_cv.notify_all();
        m_thread.join();
        throw;
    }
    std::lock_guard<std::mutex> lock(m_mutex);
    m_progress.setting_up = false;
}

void Solver::set_up() {
    m_context = std::make_unique<EglContext>();
    m_info = m_context->info();
    MemoryLimits limits;
    limits.software = m_info.software;
    limits.free_device_bytes = m_info.free_device_bytes;
    limits.max_storage_block_bytes = m_info.max_storage_block_bytes;
    m_engine = std::make_unique<Engine>(m_scene, m_settings, limits);
    m_engine->set_shot_callback([this](int done, int total) {
        std::lock_guard<std::mutex> lock(m_mutex);
        m_progress.shot = done;
        m_progress.shots = total;
    });
    return_free_memory();
    std::lock_guard<std::mutex> lock(m_mutex);
    m_progress.convergence = m_engine->convergence();
    m_progress.convergence_shown = m_engine->shown_convergence();
}

void Solver::throw_if_setup_failed() const {
    if (m_setup_error) std::rethrow_exception(m_setup_error);
}

bool Solver::wait_setup(double timeout_s) {
    {
        std::unique_lock<std::mutex> lock(m_mutex);
        if (!m_cv.wait_until(lock, deadline(timeout_s), [this] { return !m_progress.setting_up; })) return false;
    }
    throw_if_setup_failed();  // written before setting_up ended (under the mutex)
    return true;
}

Solver::~Solver() {
    m_cancel = true;
    submit([this] {
        m_engine.reset();  // GL objects die while their context is current
        m_context.reset();
    }, false);
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        m_quit = true;
    }
    m_cv.notify_all();
    if (m_thread.joinable()) m_thread.join();
}

void Solver::worker_loop() {
    for (;;) {
        std::function<void()> job;
        {
            std::unique_lock<std::mutex> lock(m_mutex);
            m_cv.wait(lock, [this] { return m_quit || !m_jobs.empty(); });
            if (m_jobs.empty()) return;  // quit once every queued job ran
            job = std::move(m_jobs.front());
            m_jobs.pop_front();
        }
        job();
    }
}

void Solver::submit(std::function<void()> job, bool wait_for_it) {
    if (!wait_for_it) {
        {
            std::lock_guard<std::mutex> lock(m_mutex);
            m_jobs.push_back(std::move(job));
        }
        m_cv.notify_all();
        return;
    }
    auto task = std::make_shared<std::packaged_task<void()>>(std::move(job));
    auto fut = task->get_future();
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        m_jobs.push_back([task] { (*task)(); });
    }
    m_cv.notify_all();
    fut.get();  // rethrows the worker's exception here
}

bool Solver::should_stop() {
    std::string reason;
    if (m_cancel) reason = "cancelled";
    else if (!m_engine->has_work()) reason = m_engine->stats().triangles == 0 && m_engine->convergence() >= 1.0
                                                 ? "nothing_to_shoot" : "converged";
    else if (m_engine->converged()) reason = "converged";
    else if (m_engine->iterations() >= m_settings.max_iterations) reason = "max_iterations";
    else if (m_settings.time_limit_s > 0.0 && m_solve_s >= m_settings.time_limit_s) reason = "time_limit";
    const Stats& st = m_engine->stats();
    if (reason.empty() && !st.region_checks.empty()) {  // a check found a region short: why it goes on
        std::lock_guard<std::mutex> lock(m_mutex);
        m_progress.shot_target = st.shot_target;
        m_progress.region_error = st.region_checks.back().second;
    }
    if (reason.empty()) return false;
    std::lock_guard<std::mutex> lock(m_mutex);
    m_progress.done = true;
    m_progress.stop_reason = reason;
    m_progress.convergence_shown = m_progress.convergence;  // the result's own figure
    return true;
}

void Solver::run_iterations(int max_steps) {
    if (!m_engine) return;  // the background setup failed: progress says so
    for (int i = 0; max_steps < 0 || i < max_steps; ++i) {
        if (should_stop()) break;
        auto t0 = std::chrono::steady_clock::now();
        {
            std::lock_guard<std::mutex> lock(m_mutex);
            m_in_iteration = true;
            m_iteration_start = t0;
        }
        m_engine->iterate();
        m_solve_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::lock_guard<std::mutex> lock(m_mutex);
        m_in_iteration = false;
        m_progress.iteration = m_engine->iterations();
        m_progress.convergence = m_engine->convergence();
        m_progress.convergence_shown = std::max(m_progress.convergence_shown, m_engine->shown_convergence());
        std::tie(m_progress.last_mesh, m_progress.last_index) = m_engine->last_shooter();
        m_progress.elapsed_s = m_solve_s;
    }
    should_stop();
}

bool Solver::step(int iterations) {
    if (iterations < 0) throw InputError("step: n must be >= 0");
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        if (m_progress.running) throw InputError("step: the solver is already running in the background");
        if (m_progress.done && !m_setup_error) return false;
    }
    submit([this, iterations] {
        throw_if_setup_failed();
        run_iterations(iterations);
    }, true);
    std::lock_guard<std::mutex> lock(m_mutex);
    return !m_progress.done;
}

void Solver::start() {
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        if (m_progress.running || m_progress.done) return;
        m_progress.running = true;
    }
    submit([this] {
        try {
            run_iterations(-1);
        } catch (const std::exception& e) {
            record_error(e);
        }
        std::lock_guard<std::mutex> lock(m_mutex);
        m_progress.running = false;
        m_cv.notify_all();
    }, false);
}

void Solver::record_error(const std::exception& e) {
    std::lock_guard<std::mutex> lock(m_mutex);
    m_progress.error = e.what();
    m_progress.done = true;
    m_progress.stop_reason = "error";
}

void Solver::cancel() { m_cancel = true; }

bool Solver::wait(double timeout_s) {
    std::unique_lock<std::mutex> lock(m_mutex);
    return m_cv.wait_until(lock, deadline(timeout_s), [this] { return m_progress.done && !m_progress.running; });
}

Progress Solver::progress() const {
    std::lock_guard<std::mutex> lock(m_mutex);
    Progress p = m_progress;
    if (m_in_iteration)
        p.elapsed_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - m_iteration_start).count();
    return p;
}

std::shared_ptr<Result> Solver::snapshot() {
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        if (m_progress.running) throw InputError("snapshot: the solver is running in the background");
    }
    if (m_result) return m_result;
    auto r = std::make_shared<Result>();
    submit([this, &r] {
        throw_if_setup_failed();
        *r = m_engine->finish();
        r->stats.solve_s = m_solve_s;
        r->stats.stop_reason = progress().stop_reason;
    }, true);
    return r;
}

std::shared_ptr<Result> Solver::result() {
    {
        std::unique_lock<std::mutex> lock(m_mutex);
        m_cv.wait(lock, [this] { return !m_progress.running && !m_progress.setting_up; });
        throw_if_setup_failed();  // its own type (MemoryError...), not the GpuError below
        if (!m_progress.error.empty()) throw GpuError("Solver background run", m_progress.error);
    }
    if (!m_result) {
        submit([this] {
            if (!progress().done) run_iterations(-1);  // result() means: run to the end
            m_engine->release_solve_buffers();
            auto r = std::make_shared<Result>(m_engine->finish());
            r->stats.solve_s = m_solve_s;
            r->stats.stop_reason = progress().stop_reason;
            r->stats.gpu = {{"vendor", m_info.vendor}, {"renderer", m_info.renderer}, {"version", m_info.version},
                            {"device_index", std::to_string(m_info.device_index)}};
            m_result = std::move(r);
            m_engine.reset();  // done: nothing reads its buffers again (step, start and snapshot check done)
            // Nor its context: llvmpipe frees the storage of the element, residual and
            // irradiance buffers only with it (deleting them gave nothing back), ~80 bytes
            // per element that a Blender session would otherwise hold until the Solver goes.
            m_context.reset();
            return_free_memory();
        }, true);
    }
    return m_result;
}

}  // namespace rb::gpu
