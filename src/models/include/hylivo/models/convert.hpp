#pragma once
// Conversion of official PyTorch checkpoints with the project's scripts
// (scripts/convert_checkpoint.py, scripts/export_superpoint_onnx.py) and
// Debian's python3-torch, installed on first use like the other packages
// (as root: apt-get; otherwise the exact command is the error).
#include <filesystem>

#include <hylivo/features/models.hpp>

namespace hylivo::models {

/// Converts `checkpoint` into `output` as `conversion` says. kModelMissing when
/// the script fails (its last output line in the message), or when PyTorch is
/// missing and cannot be installed (the message gives the apt-get command).
void convert_checkpoint(features::ModelConversion conversion, const std::filesystem::path& checkpoint,
                        const std::filesystem::path& output);

/// Loads the installed-to-be file with the code that will read it (ONNX
/// extractors run once on a blank image; matchers load their weights).
/// kModelMissing naming the file and what is wrong with it.
void validate_model(const features::ModelSpec& spec, const std::filesystem::path& file);

}  // namespace hylivo::models
