// Fuzz target render_cli: reflex_render's command line in-process (render::RenderMain) in a
// scratch folder (cli_sandbox.h gives the input format; no file follows the arguments). Every
// input must end with a documented exit code (0 written, 2 bad input, 3 output), the parser must
// refuse bad values with reflex::InputError naming the flag, and nothing may be half-written: on
// exit 0 the PNG named by --out exists and decodes; otherwise the folder is unchanged.
//
// Cost: arguments that ask for more than 320 x 240 pixels times supersample² are only parsed.

#include <string>
#include <vector>

#include "ik/errors.h"
#include "render/png_writer.h"
#include "render/render_command.h"
#include "tests/fuzz/cli_sandbox.h"
#include "tests/fuzz/fuzz_target.h"

namespace {

namespace fuzz = reflex::fuzz;

struct Call {
  std::vector<std::string> args;
  int status = -1;
};

int CallMain(void* context) {
  auto* call = static_cast<Call*>(context);
  call->status = reflex::render::RenderMain(call->args);
  return call->status;
}

}  // namespace

REFLEX_FUZZ_TARGET(render_cli) {
  fuzz::CliInput in;
  if (!fuzz::SplitCliInput(input, &in)) return;
  bool parsed = false;
  reflex::render::RenderRequest request;
  try {
    request = reflex::render::ParseRenderArgs(in.args);
    parsed = true;
  } catch (const reflex::InputError& e) {
    const std::string message = e.what();
    if (message.find("--") == std::string::npos &&
        message.find("unknown argument") == std::string::npos) {
      fuzz::Violated("a refusal that names no flag: " + message);
    }
  }
  if (parsed && !request.help &&
      static_cast<long>(request.width) * request.height * request.options.supersample *
              request.options.supersample >
          320L * 240L * 4L) {
    return;
  }
  const std::string dir = fuzz::FreshSandbox();
  const std::vector<std::string> before = fuzz::ListTree(dir);
  Call call;
  call.args = in.args;
  fuzz::InDirectory(dir, &CallMain, &call);
  const std::vector<std::string> after = fuzz::ListTree(dir);
  const int status = call.status;
  if (status != 0 && status != 2 && status != 3) {
    fuzz::Violated("reflex_render exited with the undocumented status " + std::to_string(status));
  }
  if (!parsed && status != 2) fuzz::Violated("refused arguments did not exit 2");
  for (const std::string& entry : fuzz::HalfWritten(after)) {
    fuzz::Violated("reflex_render left a half-written entry: " + entry);
  }
  if (status == 0 && !request.help) {
    const reflex::render::Image image = reflex::render::ReadPng(dir + "/" + request.out);
    if (image.width != request.width || image.height != request.height) {
      fuzz::Violated("the PNG has another size than asked for");
    }
  } else if (after != before) {
    fuzz::Violated("reflex_render exited " + std::to_string(status) + " but changed the folder");
  }
}
