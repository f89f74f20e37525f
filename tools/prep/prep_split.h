// prep_split.h: sample names and the deterministic train/test split of `qloss prep`.
//
// A sample's split depends only on its name, the seed and the test fraction, never on which
// other samples exist or the order they were made in: u = splitmix64(FNV-1a(name) ^
// splitmix64(seed)) / 2^64 (core/rng.h), and the sample is a test sample when u < fraction.
// Adding files to a dataset therefore never moves an existing sample between splits. Two
// corrections for small datasets follow the draw: with at least 2 samples and a fraction > 0 the
// test split gets at least one (the train sample of lowest u moves), and the train split keeps
// at least 2 when there are 3 or more, 1 when there are 2 (the test samples of highest u move).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace qloss {

// FNV-1a, 64-bit (Fowler, Noll, Vo; offset basis 14695981039346656037, prime 1099511628211).
uint64_t fnv1a64(const std::string& text);

// text with every character outside [A-Za-z0-9._-], and every '.' right after a '.', replaced by
// '_' ("" becomes "_"), so a name is safe as a file name and as a line of train.txt.
std::string sanitize_name(const std::string& text);

// Inputs: names (distinct, any order), test_fraction in [0, 1], seed.
// Outputs: train and test, each sorted (byte order), together holding every name once.
void split_train_test(const std::vector<std::string>& names, double test_fraction, uint64_t seed,
                      std::vector<std::string>& train, std::vector<std::string>& test);

}  // namespace qloss
