#pragma once
/// \file case_schema.hpp
/// The schema of a case file: every section and key, its type, default (from a
/// default-constructed Params), allowed range, meaning and fluid model, and the field of
/// Params it fills. parse_case reads by it, resolved_toml writes by it, and the key
/// reference docs/case-keys.md is generated from it (case_key_reference_markdown).

#include <vector>

#include "config/schema.hpp"

namespace piezoflag::config {

/// One top-level section of a case file.
struct CaseSection {
  Entry<Params> entry;
  /// Its keys are read after settle_case(), the checks across sections, which its values
  /// cannot affect ([circuit], [solver]); it is named, and its type checked, in its place
  /// when a section read before the checks follows it.
  bool after_case_checks = false;
};

/// The sections of a case, in the order that messages list them and resolved_toml and the
/// key reference write them.
const std::vector<CaseSection>& case_sections();

/// After the sections but those after_case_checks are read: has_flag, and the checks
/// that span sections (bodies and several flags need a flow, a circuit needs a flag).
void settle_case(const Section& root, Params& p);

/// Every table of a case and its keys as the key reference lists them, with the defaults
/// of a default-constructed Params, in resolved_toml's order.
std::vector<TableDoc> case_key_tables();

} // namespace piezoflag::config
