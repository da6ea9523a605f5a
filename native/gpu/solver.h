// The public solver: owns a worker thread with its own EGL context (Blender's GL context is
// never touched) and the Engine living on it. Every GL call happens on that thread; callers
// submit work and wait, poll progress, or cancel.
#pragma once

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <deque>
#include <thread>

#include "core/result.h"
#include "core/scene.h"
#include "core/settings.h"
#include "gpu/egl_context.h"

namespace rb::gpu {

class Engine;

struct Progress {
    int iteration = 0;
    double convergence = 0.0;
    double elapsed_s = 0.0;  // solve time so far
    bool done = false;
    bool running = false;
    std::string stop_reason;
    std::string error;       // set when the background run failed
    // What the last iteration shot: a mesh triangle (mesh, triangle) or a light (-1, index).
    int last_mesh = -1, last_index = -1;
};

// Info about the device the context runs on (creates a short-lived context once).
GpuInfo query_gpu_info();

class Solver {
public:
    Solver(Scene scene, Settings settings);  // runs setup; throws InputError / GpuError
    ~Solver();
    Solver(const Solver&) = delete;
    Solver& operator=(const Solver&) = delete;

    bool step(int iterations);  // blocking; false when done
    void start();               // run to the end in the background
    void cancel();
    bool wait(double timeout_s);  // true when done
    Progress progress() const;
    Result result();            // waits until done; post-processes once
    // The current state as a Result (post pass included) without ending the solve: for
    // error-versus-time curves and previews between step() calls. Not while running.
    Result snapshot();
    const GpuInfo& gpu_info() const { return m_info; }

private:
    void submit(std::function<void()> job, bool wait_for_it);
    void worker_loop();
    void run_iterations(int max_steps);  // on the worker
    bool should_stop();                  // on the worker; sets the stop reason

    Scene m_scene;
    Settings m_settings;
    GpuInfo m_info;
    std::unique_ptr<EglContext> m_context;  // worker thread only
    std::unique_ptr<Engine> m_engine;       // worker thread only
    std::optional<Result> m_result;

    std::thread m_thread;
    mutable std::mutex m_mutex;
    std::condition_variable m_cv;
    std::deque<std::function<void()>> m_jobs;
    bool m_quit = false;
    std::atomic<bool> m_cancel{false};
    Progress m_progress;  // guarded by m_mutex
    double m_solve_s = 0.0;
};

}  // namespace rb::gpu
