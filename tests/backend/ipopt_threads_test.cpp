// Ipopt's linear solver (MUMPS) is not thread-safe; IpoptRefiner serialises its solves so that
// refiners on several threads (stwp-experiment --jobs N --backend ipopt) neither crash nor
// change results.
#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "scenes.hpp"
#include "stwp/backend/ipopt_refiner.hpp"

namespace stwp::backend {
namespace {

TEST(IpoptThreads, ConcurrentRefinersMatchSequentialOnes) {
  constexpr int kThreads = 3, kPerThread = 3;
  std::vector<RefineProblem> problems;
  for (int k = 0; k < kThreads * kPerThread; ++k) problems.push_back(testing::SeededScene(100 + k, k % 3));

  std::vector<RefineResult> sequential;
  {
    IpoptRefiner refiner;
    for (const RefineProblem& p : problems) sequential.push_back(refiner.Refine(p));
  }
  std::vector<RefineResult> parallel(problems.size());
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      IpoptRefiner refiner;  // one refiner per thread, as the experiment's workers have
      for (int k = 0; k < kPerThread; ++k) {
        const int i = t * kPerThread + k;
        parallel[i] = refiner.Refine(problems[i]);
      }
    });
  }
  for (std::thread& th : threads) th.join();

  int solved = 0;
  for (std::size_t i = 0; i < problems.size(); ++i) {
    EXPECT_EQ(parallel[i].status, sequential[i].status) << "problem " << i;
    EXPECT_EQ(parallel[i].solver_status, sequential[i].solver_status) << "problem " << i;
    EXPECT_EQ(parallel[i].iterations, sequential[i].iterations) << "problem " << i;
    EXPECT_EQ(parallel[i].spline.control_points(), sequential[i].spline.control_points())
        << "problem " << i;
    solved += sequential[i].solver_status == SolverStatus::kConverged;
  }
  EXPECT_GT(solved, 0);  // the comparison is between real solves
}

}  // namespace
}  // namespace stwp::backend
