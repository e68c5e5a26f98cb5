// Speed benchmark: particle-steps per second on one core for a dense
// sheared system (Lees-Edwards, stress control on, I = 1e-2, e = 0.5),
// for several aspect ratios and system sizes. Prints a table.
//
// The packing is prepared under volume control (quick), then stress control
// is switched on and the system is sheared for a warm-up before timing.
// Q = 1 is also run through the general rod path ("1/rod"): the ratio of
// the two rows is the speed-up of the sphere shortcut. --shortcuts measures
// every shortcut against its full path instead (median of 3, alternating).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "observe/dissipation_map.hpp"
#include "sim/shear_run.hpp"
#include "system/thread_placement.hpp"

using namespace rodflow;

namespace {

// A dense sheared packing under stress control, warmed up.
Simulation prepared(double q, std::size_t n, PathChoice path) {
  RunParams p;
  p.path = path;
  p.q = q;
  p.particles = n;
  p.inertial = 1e-2;
  p.volume_fraction = 0.58;
  ShearRun prep(p);
  while (prep.phase() == Phase::Prepare) prep.advance(10000);
  Simulation sim = prep.simulation();
  StepSettings& s = sim.settings_mutable();
  s.control = ShearControl::Stress;
  s.target_pressure = p.pressure;
  if (std::getenv("GAIN0")) s.controller_gain = 0.0;
  for (int k = 0; k < 5000; ++k) sim.step(false);
  return sim;
}

// Particle-steps per second of `seconds` of stepping a copy of sim, with
// one sample step in sample_every.
double rate(const Simulation& start, int sample_every, double seconds,
            const std::function<void(Simulation&)>& setup) {
  Simulation sim = start;
  setup(sim);
  std::uint64_t steps = 0;
  const auto t0 = std::chrono::steady_clock::now();
  double elapsed = 0.0;
  while (elapsed < seconds) {
    for (int k = 0; k < 200; ++k) sim.step(k % sample_every == 0);
    steps += 200;
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return static_cast<double>(steps) * static_cast<double>(sim.particles().size()) / elapsed;
}

double median_of(std::vector<double> x) {
  std::sort(x.begin(), x.end());
  return x[x.size() / 2];
}

// Every shortcut the engine takes, against the full path on the same
// scene: median of three alternating timings of each.
int shortcuts(double seconds) {
  std::printf("%-46s %-14s %-12s %-12s %-8s\n", "shortcut", "scene", "full path", "shortcut",
              "speed-up");
  auto row = [&](const char* name, const char* scene, const Simulation& a, const Simulation& b,
                 int sample_full, int sample_short, const std::function<void(Simulation&)>& full,
                 const std::function<void(Simulation&)>& fast) {
    std::vector<double> rf, rs;
    for (int k = 0; k < 3; ++k) {
      rf.push_back(rate(a, sample_full, seconds, full));
      rs.push_back(rate(b, sample_short, seconds, fast));
    }
    const double full_rate = median_of(rf), short_rate = median_of(rs);
    std::printf("%-46s %-14s %-12.3g %-12.3g %-8.2f\n", name, scene, full_rate, short_rate,
                short_rate / full_rate);
    std::fflush(stdout);
  };
  const auto none = [](Simulation&) {};
  const Simulation s1 = prepared(1.0, 1000, PathChoice::Auto);
  const Simulation s1rod = prepared(1.0, 1000, PathChoice::Rod);
  const Simulation s2 = prepared(2.0, 1000, PathChoice::Auto);
  row("sphere path (no rotation, point distance)", "Q=1 N=1000", s1rod, s1, 200, 200, none, none);
  row("observables on sample steps only (1 in 200)", "Q=1 N=1000", s1, s1, 1, 200, none, none);
  row("observables on sample steps only (1 in 200)", "Q=2 N=1000", s2, s2, 1, 200, none, none);
  observe::DissipationMap map(2.0, 8, 8);
  row(
      "dissipation map off (cost per sample step)", "Q=2 N=1000", s2, s2, 1, 1,
      [&](Simulation& sim) { sim.set_dissipation_map(&map); }, none);
  auto every_step = [](Simulation& sim) { sim.settings_mutable().rebuild_interval = 1; };
  row("neighbour list rebuilt on demand (skin 0.3)", "Q=1 N=1000", s1, s1, 200, 200, every_step,
      none);
  row("neighbour list rebuilt on demand (skin 0.3)", "Q=2 N=1000", s2, s2, 200, 200, every_step,
      none);
  // The sort pays once the store's order has decayed (particles diffuse):
  // both start from a shuffled store, one sorts every 20 builds, one never.
  auto shuffled = [](const Simulation& sim, int sort_interval) {
    Particles p = sim.particles();
    std::vector<std::uint32_t> order(p.size());
    std::iota(order.begin(), order.end(), 0u);
    std::shuffle(order.begin(), order.end(), std::mt19937(1));
    p.permute(order);
    StepSettings st = sim.settings();
    st.sort_interval = sort_interval;
    return Simulation(std::move(p), sim.box(), sim.contact_params(), st, sim.path());
  };
  const Simulation s2big = prepared(2.0, 8000, PathChoice::Auto);
  row("locality sort (every 20 list builds)", "Q=2 N=8000", shuffled(s2big, 0), shuffled(s2big, 20),
      200, 200, none, none);
  return 0;
}

// What OpenMP costs on this machine: entering and leaving a parallel region,
// a barrier, and the speed-up of a loop with no shared data (65536 square
// roots), on 1 and 2 threads. A step of the pair kernel at N = 1000 takes
// about 50 us on one thread; these set its floor on several.
int openmp_costs() {
#if defined(_OPENMP)
  using clock = std::chrono::steady_clock;
  const int reps = 20000;
  std::vector<double> a(1 << 16, 1.5);
  double loop1 = 0.0;
  for (int t : {1, 2}) {
    place_threads(t);
    auto t0 = clock::now();
    for (int r = 0; r < reps; ++r) {
#pragma omp parallel num_threads(t)
      { asm volatile("" ::: "memory"); }
    }
    const double fork = std::chrono::duration<double>(clock::now() - t0).count() / reps * 1e6;
    t0 = clock::now();
#pragma omp parallel num_threads(t)
    for (int r = 0; r < reps; ++r) {
#pragma omp barrier
    }
    const double barrier = std::chrono::duration<double>(clock::now() - t0).count() / reps * 1e6;
    t0 = clock::now();
    for (int r = 0; r < 2000; ++r) {
#pragma omp parallel for num_threads(t) schedule(static)
      for (int i = 0; i < (1 << 16); ++i)
        a[static_cast<std::size_t>(i)] = std::sqrt(a[static_cast<std::size_t>(i)] + 1.0);
    }
    const double loop = std::chrono::duration<double>(clock::now() - t0).count() / 2000 * 1e6;
    if (t == 1) loop1 = loop;
    std::printf(
        "threads %d: parallel region %.2f us, barrier %.2f us, independent loop %.1f us "
        "(speed-up %.2f)\n",
        t, fork, barrier, loop, loop1 / loop);
  }
  return 0;
#else
  std::printf("built without OpenMP: one thread only\n");
  return 0;
#endif
}

// The steady production state of Q, N (see production below).
ShearRun production_start(double q, std::size_t n, double warm, int threads,
                          double friction = 0.0) {
  RunParams p;
  p.friction = friction;
  p.q = q;
  p.particles = n;
  p.inertial = 1e-2;
  p.seed = 3;
  p.strain_equilibrate = 0.5 * warm;
  p.strain_average = 1e6;
  ShearRun start(p);
  start.set_threads(threads);
  while (start.phase() == Phase::Prepare || start.strain() < warm) start.advance(2000);
  return start;
}

// Particle-steps per second of `run` advanced for `seconds`; also the
// listed pairs per particle and the list builds per 1000 steps.
struct Timed {
  double rate, pairs, builds_per_kstep;
};
Timed time_run(ShearRun& run, double seconds, std::size_t n) {
  const std::uint64_t steps0 = run.total_steps();
  const std::uint64_t builds0 = run.simulation().neighbor_builds();
  double pair_sum = 0.0;
  int pair_samples = 0;
  const auto t0 = std::chrono::steady_clock::now();
  double elapsed = 0.0;
  while (elapsed < seconds) {
    run.advance(2000);
    pair_sum += static_cast<double>(run.simulation().neighbor_list().size());
    ++pair_samples;
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  const double steps = static_cast<double>(run.total_steps() - steps0);
  return {steps * static_cast<double>(n) / elapsed,
          pair_sum / pair_samples / static_cast<double>(n),
          1000.0 * static_cast<double>(run.simulation().neighbor_builds() - builds0) / steps};
}

// The production kernel on one thread at each of `skins` (Verlet skins), on
// copies of the same production state, alternating: what the list's skin
// costs (--production --skins=...).
int production_skins(const std::vector<double>& qs, const std::vector<std::size_t>& ns,
                     double seconds, int reps, double warm, const std::vector<double>& skins) {
  std::printf("%-6s %-7s %-6s %-12s %-14s %-16s %-9s   (one thread, medians of %d)\n", "Q", "N",
              "skin", "pairs/part.", "builds/kstep", "particle-steps/s", "ratio", reps);
  for (double q : qs) {
    for (std::size_t n : ns) {
      const ShearRun start = production_start(q, n, warm, 1);
      std::vector<std::vector<Timed>> timed(skins.size());
      for (int r = 0; r < reps; ++r) {
        for (std::size_t v = 0; v < skins.size(); ++v) {
          place_threads(1);
          ShearRun run = start;
          run.set_skin(skins[v]);
          timed[v].push_back(time_run(run, seconds, n));
        }
      }
      std::vector<double> med(skins.size());
      for (std::size_t v = 0; v < skins.size(); ++v) {
        std::vector<double> rate, pairs, builds;
        for (const Timed& t : timed[v]) {
          rate.push_back(t.rate);
          pairs.push_back(t.pairs);
          builds.push_back(t.builds_per_kstep);
        }
        med[v] = median_of(rate);
        std::printf("%-6.3g %-7zu %-6.3g %-12.2f %-14.2f %-16.3g %-9.2f\n", q, n, skins[v],
                    median_of(pairs), median_of(builds), med[v], med[v] / med[0]);
      }
      std::fflush(stdout);
    }
  }
  return 0;
}

// The direct scatter against gathering every particle's sums from stored
// per-pair results (Simulation::set_gather_all, the scheme before it; same
// bits), on copies of one production state, alternating, on each thread
// count (--production --scatter).
int production_scatter(const std::vector<double>& qs, const std::vector<std::size_t>& ns,
                       double seconds, int reps, double warm, const std::vector<int>& threads) {
  std::printf("%-6s %-7s %-8s %-9s %-12s %-12s %-8s  (particle-steps/s, medians of %d)\n", "Q", "N",
              "threads", "shared", "gather all", "scatter", "ratio", reps);
  for (double q : qs) {
    for (std::size_t n : ns) {
      const ShearRun start = production_start(q, n, warm, threads.back());
      for (int t : threads) {
        std::vector<double> gather, scatter;
        std::size_t shared = 0;
        for (int r = 0; r < reps; ++r) {
          for (bool all : {true, false}) {
            place_threads(t);
            ShearRun run = start;
            run.set_threads(t);
            run.set_gather_all(all);
            (all ? gather : scatter).push_back(time_run(run, seconds, n).rate);
            if (!all) shared = run.simulation().shared_particles();
          }
        }
        std::printf("%-6.3g %-7zu %-8d %-9zu %-12.3g %-12.3g %-8.2f\n", q, n, t, shared,
                    median_of(gather), median_of(scatter), median_of(scatter) / median_of(gather));
        std::fflush(stdout);
      }
    }
  }
  return 0;
}

// Production: the shear phase of a real run (stress control, I = 1e-2,
// seed 3, sampling every strain 0.01) in its steady packing, reached by the
// run's own preparation and a shear strain of `warm`. Times ShearRun::advance
// (the loop of `rodflow run`) on copies of that state, alternating the
// variants (reference kernel on one thread, production kernel on 1 and 2
// threads) `reps` times; prints the medians and their ratios.
int production(const std::vector<double>& qs, const std::vector<std::size_t>& ns, double seconds,
               int reps, double warm, const std::vector<int>& thread_counts) {
  std::printf("%-6s %-7s %-8s %-7s %-12s %-11s", "Q", "N", "phi", "Z", "pairs/part.", "reference");
  for (int t : thread_counts) std::printf(" %-9s", (std::to_string(t) + " thr").c_str());
  std::printf(" %-9s", "new/ref");
  for (std::size_t k = 1; k < thread_counts.size(); ++k)
    std::printf(" %-9s", (std::to_string(thread_counts[k]) + "/1 thr").c_str());
  std::printf("   (particle-steps/s, medians of %d)\n", reps);
  for (double q : qs) {
    for (std::size_t n : ns) {
      const ShearRun start = production_start(q, n, warm, thread_counts.back());
      struct Variant {
        ForceBackend backend;
        int threads;
      };
      std::vector<Variant> variants = {{ForceBackend::Reference, 1}};
      for (int t : thread_counts) variants.push_back({ForceBackend::Auto, t});
      std::vector<std::vector<double>> rates(variants.size());
      for (int r = 0; r < reps; ++r) {
        for (std::size_t v = 0; v < variants.size(); ++v) {
          place_threads(variants[v].threads);
          ShearRun run = start;
          run.set_threads(variants[v].threads);
          run.set_force_backend(variants[v].backend);
          rates[v].push_back(time_run(run, seconds, n).rate);
        }
      }
      const auto res = start.result();
      std::printf(
          "%-6.3g %-7zu %-8.4f %-7.3f %-12.2f %-11.3g", q, n, res.get("phi").mean,
          res.get("z").mean,
          static_cast<double>(start.simulation().neighbor_list().size()) / static_cast<double>(n),
          median_of(rates[0]));
      for (std::size_t v = 1; v < variants.size(); ++v) std::printf(" %-9.3g", median_of(rates[v]));
      std::printf(" %-9.2f", median_of(rates[1]) / median_of(rates[0]));
      for (std::size_t v = 2; v < variants.size(); ++v)
        std::printf(" %-9.2f", median_of(rates[v]) / median_of(rates[1]));
      std::printf("\n");
      std::fflush(stdout);
    }
  }
  return 0;
}

// Frictional against frictionless production (--production --friction=MU):
// each in its own steady state (seed 3, the run's preparation and a shear
// strain of `warm`), the production kernel on one thread, alternating the
// two `reps` times; prints the medians, their ratio, and each state's Z.
int production_friction(const std::vector<double>& qs, const std::vector<std::size_t>& ns,
                        double seconds, int reps, double warm, double mu) {
  std::printf("%-6s %-7s %-8s %-8s %-12s %-12s %-9s   (particle-steps/s, medians of %d; mu_p %g)\n",
              "Q", "N", "Z mu=0", "Z mu>0", "mu = 0", "mu > 0", "ratio", reps, mu);
  for (double q : qs) {
    for (std::size_t n : ns) {
      const ShearRun plain = production_start(q, n, warm, 1);
      const ShearRun rough = production_start(q, n, warm, 1, mu);
      std::vector<double> rate_plain, rate_rough;
      place_threads(1);
      for (int r = 0; r < reps; ++r) {
        for (int v = 0; v < 2; ++v) {
          ShearRun run = v == 0 ? plain : rough;
          run.set_threads(1);
          run.set_force_backend(ForceBackend::Auto);
          (v == 0 ? rate_plain : rate_rough).push_back(time_run(run, seconds, n).rate);
        }
      }
      std::printf("%-6.3g %-7zu %-8.3f %-8.3f %-12.4g %-12.4g %-9.3f\n", q, n,
                  plain.result().get("z").mean, rough.result().get("z").mean, median_of(rate_plain),
                  median_of(rate_rough), median_of(rate_rough) / median_of(rate_plain));
      std::fflush(stdout);
    }
  }
  return 0;
}

std::vector<double> parse_list(const std::string& s) {
  std::vector<double> out;
  std::size_t k = 0;
  while (k < s.size()) {
    const std::size_t e = s.find(',', k);
    out.push_back(std::atof(s.substr(k, e - k).c_str()));
    if (e == std::string::npos) break;
    k = e + 1;
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<double> qs = {1.0, 1.05, 2.0, 3.0};
  std::vector<std::size_t> ns = {1000, 8000};
  double seconds = 3.0;
  bool prod = false;
  int reps = 3;
  double warm = 1.0;
  std::vector<int> thread_counts = {1};
  std::vector<double> skins;
  bool threads_given = false;
  bool scatter = false;
  double friction = 0.0;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--production") {
      prod = true;
    } else if (a.rfind("--q=", 0) == 0 && a.find(',') != std::string::npos) {
      qs = parse_list(a.substr(4));
    } else if (a.rfind("--n=", 0) == 0 && a.find(',') != std::string::npos) {
      ns.clear();
      for (double x : parse_list(a.substr(4))) ns.push_back(static_cast<std::size_t>(x));
    } else if (a.rfind("--threads=", 0) == 0) {
      thread_counts.clear();
      for (double x : parse_list(a.substr(10))) thread_counts.push_back(static_cast<int>(x));
      threads_given = true;
    } else if (a.rfind("--friction=", 0) == 0) {
      friction = std::atof(a.c_str() + 11);
    } else if (a == "--scatter") {
      scatter = true;
    } else if (a.rfind("--skins=", 0) == 0) {
      skins = parse_list(a.substr(8));
    } else if (a.rfind("--seconds=", 0) == 0) {
      seconds = std::atof(a.c_str() + 10);
    } else if (a.rfind("--reps=", 0) == 0) {
      reps = std::atoi(a.c_str() + 7);
    } else if (a.rfind("--warm=", 0) == 0) {
      warm = std::atof(a.c_str() + 7);
    } else if (a == "--quick") {
      ns = {1000};
      seconds = 1.0;
    } else if (a == "--openmp") {
      return openmp_costs();
    } else if (a == "--shortcuts") {
      return shortcuts(seconds);
    } else if (a.rfind("--q=", 0) == 0) {
      qs = {std::atof(a.c_str() + 4)};
    } else if (a.rfind("--n=", 0) == 0) {
      ns = {static_cast<std::size_t>(std::atol(a.c_str() + 4))};
    } else {
      std::fprintf(
          stderr,
          "usage: rodflow_bench [--quick] [--q=Q] [--n=N] | [--quick] --shortcuts | --openmp |\n"
          "       rodflow_bench --production [--q=Q1,Q2] [--n=N1,N2] [--threads=1,2]\n"
          "                     [--seconds=S] [--reps=R] [--warm=STRAIN] [--skins=S1,S2]\n"
          "                     [--scatter] [--friction=MU]\n");
      return 2;
    }
  }
  if (prod) {
    if (!skins.empty()) return production_skins(qs, ns, seconds, reps, warm, skins);
    if (friction > 0.0) return production_friction(qs, ns, seconds, reps, warm, friction);
    if (!threads_given) thread_counts = {1, 2};
    if (scatter) return production_scatter(qs, ns, seconds, reps, warm, thread_counts);
    return production(qs, ns, seconds, reps, warm, thread_counts);
  }
  std::printf("%-6s %-7s %-10s %-12s %-10s %-14s\n", "Q", "N", "steps", "pairs/part.", "rebuilds",
              "particle-steps/s");
  // Q = 1 also through the general rod path, to measure the sphere shortcut.
  struct Case {
    double q;
    PathChoice path;
  };
  std::vector<Case> cases;
  for (double q : qs) {
    cases.push_back({q, PathChoice::Auto});
    if (q == 1.0) cases.push_back({q, PathChoice::Rod});
  }
  for (const auto& [q, path] : cases) {
    for (std::size_t n : ns) {
      Simulation sim = prepared(q, n, path);
      const auto builds0 = sim.neighbor_builds();
      std::uint64_t steps = 0;
      const auto t0 = std::chrono::steady_clock::now();
      double elapsed = 0.0;
      while (elapsed < seconds) {
        for (int k = 0; k < 200; ++k) sim.step(k == 0);  // one sample step in 200
        steps += 200;
        elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      }
      const std::string label = path == PathChoice::Rod ? "1/rod" : std::to_string(q).substr(0, 4);
      std::printf("%-6s %-7zu %-10llu %-12.2f %-10llu %-14.3g\n", label.c_str(), n,
                  static_cast<unsigned long long>(steps),
                  static_cast<double>(sim.neighbor_list().size()) / static_cast<double>(n),
                  static_cast<unsigned long long>(sim.neighbor_builds() - builds0),
                  static_cast<double>(steps) * static_cast<double>(n) / elapsed);
      std::fflush(stdout);
    }
  }
  return 0;
}
