#pragma once
/// Deliberate bugs for the mutation check (scripts/mutants.sh, docs/testing.md).
///
/// `SPECULA_MUTANT("name")` marks a one-line bug at its site: `if (SPECULA_MUTANT("x")) ...`.
/// In a normal build it is the constant `false` and the branch compiles away (same code,
/// same images). Built with -DSPECULA_MUTANTS=ON it is true where the environment variable
/// SPECULA_MUTANT equals the name (read once per site), so one binary carries every mutant
/// and the script switches them on one at a time.
#ifdef SPECULA_MUTANTS
#include <cstdlib>
#include <cstring>

namespace specula::mutant {
inline bool active(const char* name) {
    static const char* const chosen = std::getenv("SPECULA_MUTANT");
    return chosen && std::strcmp(chosen, name) == 0;
}
}  // namespace specula::mutant

#define SPECULA_MUTANT(name)                                                   \
    ([] {                                                                      \
        static const bool specula_mutant_on = ::specula::mutant::active(name); \
        return specula_mutant_on;                                              \
    }())
#else
#define SPECULA_MUTANT(name) false
#endif
