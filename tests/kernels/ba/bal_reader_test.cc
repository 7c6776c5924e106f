// BAL files: a small problem parsed value by value, a round trip through WriteBalProblem, and every kind of bad
// file giving an error that names the file and line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "kernels/ba/bal_reader.h"
#include "kernels/ba/bundle_adjuster.h"
#include "kernels/ba/rotation.h"

namespace attslam::kernels::ba {
namespace {

// 2 cameras, 3 points, 4 observations.
constexpr const char* kGood =
    "2 3 4\n"
    "0 0 -3.859900e+02 3.871200e+02\n"
    "1 0 -3.844000e+01 4.921200e+02\n"
    "0 1 -6.679200e+02 1.231100e+02\n"
    "1 2 -5.991800e+02 4.079300e+02\n"
    "1.5741515216437163e-02\n-1.2790936163850642e-02\n-4.4008498081980789e-03\n-3.4093839577186584e-02\n"
    "-1.0751387104921525e-01\n1.1202240291236032e+00\n3.9975152639358436e+02\n-3.1770643852803579e-07\n"
    "5.8820490534594022e-13\n"
    "1.5730590095937272e-02\n-1.2624708158773207e-02\n-1.1286587647174299e-02\n-8.5667661408224093e-03\n"
    "-1.2184183839712564e-01\n7.1939378311211029e-01\n4.0201338832306001e+02\n-3.7804765613897417e-07\n"
    "9.3074311107356854e-13\n"
    "-1.2\n0.5\n-7.0\n"
    "0.3\n-0.4\n-6.5\n"
    "1.0\n1.0\n-8.0\n";

class BalReader : public ::testing::Test {
 protected:
  std::string Write(const std::string& name, const std::string& text) {
    const std::filesystem::path p = std::filesystem::path(::testing::TempDir()) / name;
    std::ofstream(p) << text;
    return p.string();
  }
  static std::string Replace(std::string s, const std::string& from, const std::string& to) {
    const auto pos = s.find(from);
    EXPECT_NE(pos, std::string::npos);
    return s.replace(pos, from.size(), to);
  }
  void ExpectError(const std::string& text, const std::string& path_line, const std::string& what) {
    const std::string path = Write("bad.txt", text);
    Result<Problem> p = ReadBalProblem(path);
    ASSERT_FALSE(p.ok());
    EXPECT_EQ(p.status().code(), StatusCode::kParseError);
    EXPECT_NE(p.status().message().find(path + ":" + path_line + ": "), std::string::npos) << p.status().message();
    EXPECT_NE(p.status().message().find(what), std::string::npos) << p.status().message();
  }
};

TEST_F(BalReader, ParsesEveryValue) {
  Result<Problem> p = ReadBalProblem(Write("good.txt", kGood));
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_EQ(p->model, CameraModel::kBal);
  ASSERT_EQ(p->cameras.size(), 2u);
  ASSERT_EQ(p->points.size(), 3u);
  ASSERT_EQ(p->observations.size(), 4u);
  EXPECT_EQ(p->observations[2].camera, 0);
  EXPECT_EQ(p->observations[2].point, 1);
  EXPECT_DOUBLE_EQ(p->observations[2].uv.x(), -6.679200e+02);
  EXPECT_DOUBLE_EQ(p->observations[3].uv.y(), 4.079300e+02);
  EXPECT_DOUBLE_EQ(p->observations[0].information, 1.0);
  EXPECT_DOUBLE_EQ(p->observations[0].weight, 1.0);
  const Eigen::Vector3d aa(1.5730590095937272e-02, -1.2624708158773207e-02, -1.1286587647174299e-02);
  EXPECT_LT((AngleAxisFromQuaternion(p->cameras[1].q_c_w) - aa).norm(), 1e-15);
  EXPECT_DOUBLE_EQ(p->cameras[1].t_c_w.z(), 7.1939378311211029e-01);
  EXPECT_DOUBLE_EQ(p->cameras[1].intrinsics[0], 4.0201338832306001e+02);
  EXPECT_DOUBLE_EQ(p->cameras[1].intrinsics[2], 9.3074311107356854e-13);
  EXPECT_DOUBLE_EQ(p->points[2].p_w.z(), -8.0);
  EXPECT_FALSE(p->cameras[0].fixed);
}

TEST_F(BalReader, WriteReadRoundTrip) {
  Result<Problem> p = ReadBalProblem(Write("good.txt", kGood));
  ASSERT_TRUE(p.ok());
  const std::string out = (std::filesystem::path(::testing::TempDir()) / "round.txt").string();
  ASSERT_TRUE(WriteBalProblem(out, *p).ok());
  Result<Problem> q = ReadBalProblem(out);
  ASSERT_TRUE(q.ok()) << q.status().ToString();
  for (std::size_t c = 0; c < p->cameras.size(); ++c) {
    EXPECT_LT(p->cameras[c].q_c_w.angularDistance(q->cameras[c].q_c_w), 1e-15);
    EXPECT_EQ(p->cameras[c].t_c_w, q->cameras[c].t_c_w);
    EXPECT_EQ(p->cameras[c].intrinsics, q->cameras[c].intrinsics);
  }
  for (std::size_t i = 0; i < p->observations.size(); ++i) EXPECT_EQ(p->observations[i].uv, q->observations[i].uv);
}

TEST_F(BalReader, TruncatedFile) {
  const std::string text(kGood);
  ExpectError(text.substr(0, text.size() - 5), "32", "unexpected end of file: expected point 2 of 3, coordinate 3");
  ExpectError(text.substr(0, text.find("1 2 -5.99")), "5", "unexpected end of file: expected observation 3 of 4");
  ExpectError("", "1", "expected header field num_cameras");
}

TEST_F(BalReader, CountsThatDoNotMatchTheData) {
  ExpectError(Replace(kGood, "2 3 4\n", "2 3 5\n"), "6",
              "observation 4 of 5, camera index: expected an integer, found '1.5741515216437163e-02' (does the "
              "header's num_observations match the data?)");
  ExpectError(std::string(kGood) + "2.0\n", "33", "unexpected data '2.0' after the 3 points");
  ExpectError(Replace(kGood, "2 3 4\n", "2 2 4\n"), "5", "point index 2 out of range [0, 2)");
  ExpectError(Replace(kGood, "1 0 -3.844", "7 0 -3.844"), "3", "camera index 7 out of range [0, 2)");
  ExpectError(Replace(kGood, "2 3 4\n", "0 3 4\n"), "1", "num_cameras must be in [1, 1e9]");
}

TEST_F(BalReader, NonFiniteAndNonNumericValues) {
  ExpectError(Replace(kGood, "-3.844000e+01", "nan"), "3", "observation 1 of 4, x: not a finite number ('nan')");
  ExpectError(Replace(kGood, "4.921200e+02", "inf"), "3", "observation 1 of 4, y: not a finite number");
  ExpectError(Replace(kGood, "-7.0\n", "abc\n"), "26",
              "point 0 of 3, coordinate 3 of 3: expected a number, found 'abc'");
  ExpectError(Replace(kGood, "0 1 -6.679", "0 x -6.679"), "4", "expected an integer, found 'x'");
}

TEST_F(BalReader, MissingFile) {
  Result<Problem> p = ReadBalProblem("/nonexistent/problem.txt");
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.status().code(), StatusCode::kNotFound);
}

TEST_F(BalReader, SmallProblemSolves) {
  Result<Problem> p = ReadBalProblem(Write("good.txt", kGood));
  ASSERT_TRUE(p.ok());
  SolverOptions o;
  o.max_iterations = 5;
  Result<SolverSummary> s = Solve(o, &*p);  // 4 residuals, 27 parameters: LM's damping keeps it solvable
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_LE(s->final_cost, s->initial_cost);
}

}  // namespace
}  // namespace attslam::kernels::ba
