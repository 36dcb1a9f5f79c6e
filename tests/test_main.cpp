// The test runner: doctest's own main, plus
//  * a run whose filters select no test case fails (exit 1): a mistyped --test-suite or
//    --test-case must not pass with 0 cases;
//  * --list-labelled-suites prints "suite label" per suite (unit suites first, then
//    validation, then slow; each group in file order), which tests/add_suites.cmake turns
//    into ctest entries. It fails (exit 1, the reasons on stderr) on a test case outside
//    any suite, a suite without a label, a suite given two labels, or a suite name that
//    cannot be a ctest name and a --test-suite filter.
#define DOCTEST_CONFIG_IMPLEMENT
#include "test_helpers.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstring>
#include <iostream>
#include <map>
#include <ostream>
#include <string>
#include <vector>

namespace {

using piezoflag::testing::suite_label_records;

/// Empty implementations of every IReporter event, for the two reporters below.
struct QuietReporter : doctest::IReporter {
  void report_query(const doctest::QueryData&) override {}
  void test_run_start() override {}
  void test_run_end(const doctest::TestRunStats&) override {}
  void test_case_start(const doctest::TestCaseData&) override {}
  void test_case_reenter(const doctest::TestCaseData&) override {}
  void test_case_end(const doctest::CurrentTestCaseStats&) override {}
  void test_case_exception(const doctest::TestCaseException&) override {}
  void subcase_start(const doctest::SubcaseSignature&) override {}
  void subcase_end() override {}
  void log_assert(const doctest::AssertData&) override {}
  void log_message(const doctest::MessageData&) override {}
  void test_case_skipped(const doctest::TestCaseData&) override {}
};

/// A listener (it sees every run beside the chosen reporter): how many test cases the
/// filters selected. Queries (--list-*, --count, --help) do not end a run.
struct SelectionCounter : QuietReporter {
  static inline bool run_ended = false;
  static inline unsigned selected = 0;
  explicit SelectionCounter(const doctest::ContextOptions&) {}
  void test_run_end(const doctest::TestRunStats& stats) override {
    run_ended = true;
    selected = stats.numTestCasesPassingFilters;
  }
};
REGISTER_LISTENER("piezoflag_selection_counter", 1, SelectionCounter);

constexpr std::array<const char*, 3> kLabels{"unit", "validation", "slow"};

bool usable_suite_name(const std::string& name) {
  if (name.empty()) return false;
  for (const char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

/// The reporter for --list-labelled-suites, given every test case by --list-test-cases.
struct LabelledSuites : QuietReporter {
  static inline bool ok = true;
  std::ostream& out;
  explicit LabelledSuites(const doctest::ContextOptions& o) : out(*o.cout) {}

  void report_query(const doctest::QueryData& q) override {
    if (q.data == nullptr) return; // --help, --version
    std::map<std::string, std::vector<std::string>> labels_of;
    for (const auto& r : suite_label_records())
      labels_of[r.suite].push_back(r.label);

    auto fail = [](const std::string& why) {
      std::cerr << "piezoflag_tests --list-labelled-suites: " << why << "\n";
      ok = false;
    };
    std::vector<std::string> suites; // in file order, each once
    for (unsigned i = 0; i < q.num_data; ++i) {
      const doctest::TestCaseData& tc = *q.data[i];
      const std::string where = std::string(tc.m_file.c_str()) + ":" + std::to_string(tc.m_line);
      const std::string suite = tc.m_test_suite ? tc.m_test_suite : "";
      if (suite.empty()) {
        fail(where + ": test case \"" + tc.m_name +
             "\" is in no TEST_SUITE, so no ctest entry would run it");
        continue;
      }
      if (std::find(suites.begin(), suites.end(), suite) != suites.end()) continue;
      suites.push_back(suite);
      if (!usable_suite_name(suite))
        fail(where + ": suite \"" + suite +
             "\": a suite name is letters, digits and '_' (it names a ctest entry)");
      const auto it = labels_of.find(suite);
      if (it == labels_of.end()) {
        fail(where + ": suite \"" + suite + "\" has no label: write TEST_SUITE(\"" + suite +
             "\" * piezoflag::testing::unit) (or validation, slow)");
        continue;
      }
      for (const std::string& l : it->second)
        if (l != it->second.front())
          fail(where + ": suite \"" + suite + "\" is labelled both " + it->second.front() +
               " and " + l);
    }
    if (!ok) return;
    for (const char* label : kLabels)
      for (const std::string& suite : suites)
        if (labels_of[suite].front() == label) out << suite << " " << label << "\n";
  }
};
REGISTER_REPORTER("piezoflag_labelled_suites", 1, LabelledSuites);

} // namespace

int main(int argc, char** argv) {
  bool list_labelled = false;
  std::vector<const char*> args;
  for (int i = 0; i < argc; ++i) {
    if (i > 0 && std::strcmp(argv[i], "--list-labelled-suites") == 0)
      list_labelled = true;
    else
      args.push_back(argv[i]);
  }
  if (list_labelled) {
    args.push_back("--list-test-cases");
    args.push_back("--reporters=piezoflag_labelled_suites");
  }

  doctest::Context context;
  context.applyCommandLine(static_cast<int>(args.size()), args.data());
  const int rc = context.run();

  if (list_labelled) return LabelledSuites::ok ? rc : 1;
  if (SelectionCounter::run_ended && SelectionCounter::selected == 0) {
    std::cerr << "piezoflag_tests: the filters select no test case (a mistyped --test-suite "
                 "or --test-case?); `piezoflag_tests --list-test-suites` lists the suites\n";
    return 1;
  }
  return rc;
}
