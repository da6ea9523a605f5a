// The public solver: owns a worker thread with its own EGL context (Blender's GL context is
// never touched) and the Engine living on it. Every GL call happens on that thread; callers
// submit work and wait, poll progress, or cancel.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <deque>
#include <exception>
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
    // What a progress bar shows (Engine::shown_convergence): within a batch of shots that one
    // reduction ranked, `convergence` holds still (the street at Balanced: 2.8% from iteration
    // 1 to 16, 70 s); this one moves with each shot and never goes back.
    // `convergence` when the solve is done.
    double convergence_shown = 0.0;
    double elapsed_s = 0.0;  // solve time so far, the running iteration's included
    bool done = false;
    bool running = false;
    std::string stop_reason;
    std::string error;       // set when the background run failed
    // What the last iteration shot: a mesh triangle (mesh, triangle) or a light (-1, index).
    int last_mesh = -1, last_index = -1;
    // Within the running (or, between iterations, the last) iteration: visibility maps
    // shot so far and in all. A large scene's iteration shoots many blocks and takes
    // seconds; these move while iteration and convergence stand still.
    int shot = 0, shots = 0;
    // The setup (atlas, elements, GPU buffers) still runs: a Solver made with
    // background_setup returns at once and sets up on its worker (seconds on a large scene).
    bool setting_up = false;
    // Settings::region_check held the solve past the target: the shot fraction it now aims
    // at, and the worst regions' estimated error at the last check (-1: not held).
    double shot_target = -1.0, region_error = -1.0;
};

// Info about the device the context runs on (creates a short-lived context once).
GpuInfo query_gpu_info();

class Solver {
public:
    // Runs the setup and throws InputError / GpuError / MemoryLimitError; with
    // background_setup it returns at once and the setup runs on the worker: its error is
    // thrown by wait_setup(), step(), snapshot() and result(), and is progress().error.
    Solver(Scene scene, Settings settings, bool background_setup = false);
    ~Solver();
    Solver(const Solver&) = delete;
    Solver& operator=(const Solver&) = delete;

    bool step(int iterations);  // blocking; false when done
    void start();               // run to the end in the background
    void cancel();
    bool wait(double timeout_s);  // true when done
    // True once set up (at once without background_setup); rethrows the setup's error.
    bool wait_setup(double timeout_s);
    Progress progress() const;
    // Waits until done and reads the answer back once; the engine (its GPU buffers) is freed
    // then. Shared, not copied: the Solver and every caller hold the same Result. If the read-
    // back fails (out of memory), the engine is kept and result() can be called again.
    std::shared_ptr<Result> result();
    // The current state as a Result without ending the solve: for error-versus-time curves
    // and previews between step() calls. Not while running.
    std::shared_ptr<Result> snapshot();
    const GpuInfo& gpu_info() const { return m_info; }

private:
    void submit(std::function<void()> job, bool wait_for_it);
    void set_up();                        // on the worker: context and engine
    void throw_if_setup_failed() const;   // on the worker, before touching the engine
    void record_error(const std::exception& e);  // progress: done, stop reason "error"
    void worker_loop();
    void run_iterations(int max_steps);  // on the worker
    bool should_stop();                  // on the worker; sets the stop reason

    Scene m_scene;
    Settings m_settings;
    GpuInfo m_info;
    std::unique_ptr<EglContext> m_context;  // worker thread only
    std::unique_ptr<Engine> m_engine;       // worker thread only
    std::shared_ptr<Result> m_result;
    std::exception_ptr m_setup_error;       // written by the worker before setting_up ends

    std::thread m_thread;
    mutable std::mutex m_mutex;
    std::condition_variable m_cv;
    std::deque<std::function<void()>> m_jobs;
    bool m_quit = false;
    std::atomic<bool> m_cancel{false};
    Progress m_progress;  // guarded by m_mutex
    double m_solve_s = 0.0;
    // Guarded by m_mutex: when the running iteration began (elapsed_s counts it live).
    bool m_in_iteration = false;
    std::chrono::steady_clock::time_point m_iteration_start;
};

}  // namespace rb::gpu
