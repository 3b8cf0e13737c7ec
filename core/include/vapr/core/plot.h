// gnuplot, run the same way by every report that draws (simulate, search, trade, synth): the
// script names its image through `outfile`, the run gives it a temporary name that is renamed
// into place only when gnuplot succeeded (an image is never half-written), and a failure keeps
// gnuplot's log beside the script.
#pragma once

#include <filesystem>
#include <string>

namespace vapr {

/// The gnuplot on PATH, or "" when there is none.
std::string find_gnuplot();

/// The script lines that send its output to `image` ("x.png") unless the run sets `outfile`.
std::string gnuplot_output(const std::string& image);

/// Runs `gnuplot` on dir/`name`.gp (written by the caller) in `dir`, drawing dir/`name`.`ext`.
/// False when gnuplot is empty or failed; the log is then dir/`name`.gnuplot.log.
bool run_gnuplot(const std::filesystem::path& dir, const std::string& gnuplot, const std::string& name,
                 const std::string& ext);

}  // namespace vapr
