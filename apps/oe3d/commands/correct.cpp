// oe3d correct MEMORY --category NAME VIEW: the teacher's correction of a wrong answer.
#include <cstdio>

#include "command.h"
#include "memory_common.h"

namespace oe3d::cli {
namespace {

struct CorrectOptions {
    MemoryOptions common;
    std::string category;
    std::string view;
};

int RunCorrect(const CorrectOptions& options) {
    auto memory =
        memory::Memory::Open(options.common.memory, memory::Mode::kWrite, options.common.Timeout());
    const auto views = LoadViewsWhileReading(memory, {options.view});
    const auto before = memory.Recognize(views[0]);
    const auto result = memory.Correct(views[0], options.category, options.view);
    if (options.common.json) {
        auto json = ToJson(result);
        json["was"] = before.category;
        PrintJson(json);
    } else {
        std::printf("%s: was recognized as '%s'; stored as an instance of '%s'%s (%d instances)\n",
                    options.view.c_str(), before.category.c_str(), result.category.c_str(),
                    result.created ? " (new category)" : "", result.category_instances);
    }
    FinishNow(0);
}

std::function<int()> SetupCorrect(CLI::App& app) {
    auto options = std::make_shared<CorrectOptions>();
    AddMemoryOptions(app, options->common);
    app.add_option("--category", options->category, "The view's true category")->required();
    app.add_option("VIEW", options->view, "The object view (.pcd or .ply)")->required();
    SetExample(app, "oe3d correct kitchen.oe3d --category mug views/mug_7.pcd");
    return [options] { return RunCorrect(*options); };
}

}  // namespace

OE3D_COMMAND("correct", "Correct a wrong answer: store a view under its true category",
             SetupCorrect);

}  // namespace oe3d::cli
