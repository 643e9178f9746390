// `fitmodel fit`: the reduced 7-dof ride model fitted from the multibody model (paper section 3)
// and written with its provenance. The fit itself is reduced::fit_reduced_model(); this is the
// command around it: the vehicle check, the files and the report printed.
#pragma once

#include <string>

#include "reduced_fit/fit.h"

namespace ridesense::pipeline {

/// What `fitmodel fit` was asked for.
struct FitModelRequest {
  std::string vehicle_path;  ///< vehicle config (paper Tables 1-3)
  std::string model_path;    ///< reduced model file to write (io/reduced_model_file.h)
  std::string samples_path;  ///< CSV of multibody samples vs polynomials; empty = none
  reduced::FitOptions options;
};

/// The samples CSV (for scripts/plot_fit.py): header
/// "corner,travel_m,strut_length_m,quantity,multibody,polynomial", then one row per sample of
/// `fit` (travel and strut length [m], the quantity's multibody value and polynomial, %.17g).
std::string fit_samples_csv(const reduced::FitResult& fit);

/// Loads the vehicle and checks that it assembles (io::ConfigError otherwise), fits, writes the
/// samples CSV (if samples_path is not empty) and then the model file, last and only if
/// everything before it succeeded: it is what the next stage reads. Returns the report to print:
/// "fitmodel: wrote <model> (vehicle hash <hash>) in <wall> s", then per corner the static
/// strut length, lever arms a_i, b_i [m], the static motion ratio, the rms residuals of MR and
/// f* [m].
std::string fit_model_files(const FitModelRequest& request);

}  // namespace ridesense::pipeline
