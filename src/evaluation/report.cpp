#include "oe3d/evaluation/report.h"

#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "oe3d/core/error.h"

extern char** environ;

namespace oe3d::evaluation {

using nlohmann::json;

namespace {

std::string Format(const char* format, double value) {
    char text[64];
    std::snprintf(text, sizeof text, format, value);
    return text;
}

std::string Escape(const std::string& text) {
    std::string out;
    for (const char c : text) {
        switch (c) {
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '&':
                out += "&amp;";
                break;
            case '"':
                out += "&quot;";
                break;
            default:
                out += c;
        }
    }
    return out;
}

// A label for gnuplot's double-quoted strings.
std::string GnuplotQuoted(const std::string& text) {
    std::string out = "\"";
    for (const char c : text) {
        if (c == '"' || c == '\\') out += '\\';
        if (c == '_') out += "\\\\";  // no subscripts in enhanced text
        out += c;
    }
    return out + "\"";
}

// A file path for gnuplot's double-quoted strings (no enhanced-text escapes).
std::string GnuplotPath(const std::string& path) {
    std::string out = "\"";
    for (const char c : path) {
        if (c == '"' || c == '\\') out += '\\';
        out += c;
    }
    return out + "\"";
}

std::string Label(const json& r) {
    std::string label = r.value("method", std::string("?"));
    if (r["kind"] == "crossval" && r.contains("protocol")) {
        label += " (" + r["protocol"].value("split", std::string("view")) + ")";
    }
    return label;
}

void WriteText(const std::filesystem::path& file, const std::string& text) {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out) throw IoError(file.string() + ": write failed");
}

// Writes <stem>.gp that draws `body` once as SVG and once as PNG.
void Draw(const std::filesystem::path& dir, const std::string& stem, const std::string& setup,
          const std::string& plot, const std::string& gnuplot, int width = 900, int height = 500) {
    std::ostringstream gp;
    gp << "set encoding utf8\n";
    gp << setup << "\n";
    gp << "set terminal svg size " << width << "," << height
       << " dynamic enhanced font 'Helvetica,13' background rgb 'white'\n";
    gp << "set output " << GnuplotPath((dir / (stem + ".svg")).string()) << "\n" << plot << "\n";
    gp << "set terminal pngcairo size " << width << "," << height
       << " enhanced font 'Helvetica,11' background rgb 'white'\n";
    gp << "set output " << GnuplotPath((dir / (stem + ".png")).string()) << "\n" << plot << "\n";
    gp << "unset output\n";
    const auto script = dir / (stem + ".gp");
    WriteText(script, gp.str());
    RunGnuplot(gnuplot, script);
}

std::string MeanStdText(const json& v, const char* format) {
    return Format(format, v.value("mean", 0.0)) + " ± " + Format(format, v.value("std", 0.0));
}

}  // namespace

void RunGnuplot(const std::string& program, const std::filesystem::path& script) {
    const std::string script_text = script.string();
    std::vector<char*> argv = {const_cast<char*>(program.c_str()),
                               const_cast<char*>(script_text.c_str()), nullptr};
    // The scripts are UTF-8 (set encoding utf8); under a locale whose character set has no
    // degree sign (C, POSIX: a fresh machine's) gnuplot warns that it cannot convert one. The
    // machine's locale is replaced by C.UTF-8 for gnuplot alone.
    static char kLocale[] = "LC_ALL=C.UTF-8";
    std::vector<char*> env;
    for (char** entry = environ; *entry != nullptr; ++entry) {
        if (std::strncmp(*entry, "LC_ALL=", 7) != 0) env.push_back(*entry);
    }
    env.push_back(kLocale);
    env.push_back(nullptr);
    pid_t pid = 0;
    const int spawned =
        ::posix_spawnp(&pid, program.c_str(), nullptr, nullptr, argv.data(), env.data());
    if (spawned != 0) {
        throw IoError(script_text + ": cannot run " + program + " (" + std::strerror(spawned) +
                      "; install gnuplot-nox)");
    }
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0) {
        if (errno != EINTR) throw IoError(script_text + ": waiting for gnuplot failed");
    }
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
        throw IoError(script_text + ": cannot run " + program +
                      " (not found; install gnuplot-nox)");
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        throw IoError(script_text + ": gnuplot failed (exit status " +
                      std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")");
    }
}

std::filesystem::path MakeReport(std::span<const json> results,
                                 const std::filesystem::path& out_dir,
                                 const ReportOptions& options) {
    if (results.empty()) throw InvalidInput("report: no results given");
    std::error_code error;
    std::filesystem::create_directories(out_dir, error);
    if (error) throw IoError(out_dir.string() + ": cannot create: " + error.message());

    std::vector<const json*> crossval, open;
    for (const auto& r : results) {
        if (r["kind"] == "crossval") crossval.push_back(&r);
        if (r["kind"] == "open-ended") open.push_back(&r);
    }
    std::ostringstream html;
    html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>oe3d report</title>\n"
         << "<style>body{font-family:Helvetica,Arial,sans-serif;margin:24px;max-width:1200px}"
         << "table{border-collapse:collapse;margin:12px 0}td,th{border:1px solid #bbb;"
         << "padding:4px 10px;text-align:right}th{background:#eee}td:first-child,th:first-child"
         << "{text-align:left}img{max-width:100%;border:1px solid #ddd;margin:8px 0}"
         << "</style></head><body>\n<h1>oe3d evaluation report</h1>\n";

    if (!open.empty()) {
        // One data file per result: question, accuracy, known; and its introductions.
        std::string accuracy_plot = "plot 0.67 with lines dashtype 2 lc rgb '#888888' title 'tau'";
        std::string known_plot = "plot ";
        for (std::size_t i = 0; i < open.size(); ++i) {
            const auto& r = *open[i];
            const auto& runs = r["runs"];
            if (runs.empty()) continue;
            const auto& run =
                runs[std::min<std::size_t>(static_cast<std::size_t>(options.run), runs.size() - 1)];
            std::ostringstream curve, intro;
            const auto& acc = run["curve_accuracy"];
            const auto& known = run["curve_known"];
            for (std::size_t q = 0; q < acc.size(); ++q) {
                curve << q + 1 << " " << acc[q].get<double>() << " " << known[q].get<int>() << "\n";
            }
            for (const auto& in : run["introductions"]) {
                const int q = in["question"].get<int>();
                if (q == 0) continue;
                intro << q << " " << acc[static_cast<std::size_t>(q - 1)].get<double>() << "\n";
            }
            const auto data = out_dir / ("open_ended_" + std::to_string(i) + ".dat");
            const auto intro_data = out_dir / ("open_ended_" + std::to_string(i) + "_intro.dat");
            WriteText(data, curve.str());
            WriteText(intro_data, intro.str());
            const std::string label = Label(r);
            const std::string lc = " lc " + std::to_string(i + 1);
            accuracy_plot += ", " + GnuplotPath(data.string()) + " using 1:2 with lines" + lc +
                             " lw 1.5 title " + GnuplotQuoted(label) + ", " +
                             GnuplotPath(intro_data.string()) + " using 1:2 with points" + lc +
                             " pt 7 ps 0.6 notitle";
            known_plot += std::string(i ? ", " : "") + GnuplotPath(data.string()) +
                          " using 1:3 with steps" + lc + " lw 2 title " + GnuplotQuoted(label);
        }
        const std::string run_text = "run " + std::to_string(options.run);
        Draw(out_dir, "open_ended_accuracy",
             "set title 'Protocol accuracy (" + run_text +
                 "; dots: a new category is introduced)'\nset xlabel 'question'\n"
                 "set ylabel 'protocol accuracy'\nset yrange [0:1.05]\nset key bottom right\n"
                 "set grid",
             accuracy_plot, options.gnuplot);
        Draw(out_dir, "open_ended_categories",
             "set title 'Learned categories (" + run_text +
                 ")'\nset xlabel 'question'\nset ylabel 'known categories'\n"
                 "set key bottom right\nset grid\nset yrange [0:*]",
             known_plot, options.gnuplot);

        html << "<h2>Open-ended evaluation (simulated teacher)</h2>\n<table><tr><th>method</th>"
             << "<th>runs</th><th>QCI</th><th>ALC</th><th>AIC</th><th>GCA</th><th>APA</th>"
             << "<th>ends</th><th>seconds</th></tr>\n";
        for (const auto* r : open) {
            const auto& s = (*r)["summary"];
            std::map<std::string, int> ends;
            for (const auto& run : (*r)["runs"]) ++ends[run.value("end", std::string("?"))];
            std::string end_text;
            for (const auto& [name, count] : ends) {
                end_text += (end_text.empty() ? "" : ", ") + name + " " + std::to_string(count);
            }
            html << "<tr><td>" << Escape(Label(*r)) << "</td><td>" << (*r)["runs"].size()
                 << "</td><td>" << MeanStdText(s["qci"], "%.1f") << "</td><td>"
                 << MeanStdText(s["alc"], "%.2f") << "</td><td>" << MeanStdText(s["aic"], "%.2f")
                 << "</td><td>" << MeanStdText(s["gca"], "%.3f") << "</td><td>"
                 << MeanStdText(s["apa"], "%.3f") << "</td><td>" << Escape(end_text) << "</td><td>"
                 << Format("%.1f", r->value("seconds", 0.0)) << "</td></tr>\n";
        }
        html << "</table>\n<img src=\"open_ended_accuracy.svg\">\n"
             << "<img src=\"open_ended_categories.svg\">\n";
    }

    if (!crossval.empty()) {
        std::ostringstream bars;
        for (std::size_t i = 0; i < crossval.size(); ++i) {
            const auto& r = *crossval[i];
            bars << i << " " << r["accuracy"]["mean"].get<double>() << " "
                 << r["accuracy"]["std"].get<double>() << " " << GnuplotPath(Label(r)) << "\n";
        }
        WriteText(out_dir / "crossval_accuracy.dat", bars.str());
        Draw(out_dir, "crossval_accuracy",
             "set title 'Cross-validation accuracy (mean and std over folds)'\n"
             "set ylabel 'accuracy'\nset yrange [0:1]\nset style fill solid 0.6 border -1\n"
             "set boxwidth 0.6\nset grid ytics\nset xtics rotate by -30\nset xrange [-0.7:" +
                 std::to_string(crossval.size()) + "-0.3]",
             "plot " + GnuplotPath((out_dir / "crossval_accuracy.dat").string()) +
                 " using 1:2:xtic(4) with boxes lc rgb '#4477aa' notitle, '' using 1:2:3 with "
                 "yerrorbars lc rgb 'black' pt 0 notitle, '' using 1:2:(sprintf('%.3f',$2)) "
                 "with labels offset 0,1 notitle",
             options.gnuplot);

        // Per-category accuracy: rows = categories, one column per result.
        const auto& categories = (*crossval.front())["categories"];
        std::ostringstream per;
        for (const auto& c : categories) {
            per << GnuplotPath(c.get<std::string>());
            for (const auto* r : crossval) {
                per << " " << (*r)["per_category_accuracy"].value(c.get<std::string>(), 0.0);
            }
            per << "\n";
        }
        WriteText(out_dir / "per_category.dat", per.str());
        std::string per_plot = "plot ";
        for (std::size_t i = 0; i < crossval.size(); ++i) {
            per_plot += std::string(i ? ", " : "") +
                        GnuplotPath((out_dir / "per_category.dat").string()) + " using " +
                        std::to_string(i + 2) + (i == 0 ? ":xtic(1)" : "") + " title " +
                        GnuplotQuoted(Label(*crossval[i]));
        }
        Draw(out_dir, "per_category",
             "set title 'Per-category accuracy (cross-validation)'\nset style data histograms\n"
             "set style histogram clustered gap 1\nset style fill solid 0.8 border -1\n"
             "set yrange [0:1.05]\nset ylabel 'accuracy'\nset xtics rotate by -45\n"
             "set key outside right top\nset grid ytics",
             per_plot, options.gnuplot, 1200, 520);

        html << "<h2>Cross-validation</h2>\n<table><tr><th>method</th><th>split</th>"
             << "<th>folds</th><th>seed</th><th>accuracy (mean ± std over folds)</th>"
             << "<th>overall</th><th>seconds</th></tr>\n";
        for (const auto* r : crossval) {
            const auto& p = (*r)["protocol"];
            html << "<tr><td>" << Escape(r->value("method", std::string("?"))) << "</td><td>"
                 << Escape(p.value("split", std::string("?"))) << "</td><td>" << p.value("folds", 0)
                 << "</td><td>" << p.value("seed", 0) << "</td><td>"
                 << MeanStdText((*r)["accuracy"], "%.4f") << "</td><td>"
                 << Format("%.4f", r->value("overall_accuracy", 0.0)) << "</td><td>"
                 << Format("%.1f", r->value("seconds", 0.0)) << "</td></tr>\n";
        }
        html << "</table>\n<img src=\"crossval_accuracy.svg\">\n<img src=\"per_category.svg\">\n";
        html << "<h3>Per-category accuracy</h3>\n<table><tr><th>category</th>";
        for (const auto* r : crossval) html << "<th>" << Escape(Label(*r)) << "</th>";
        html << "</tr>\n";
        for (const auto& c : categories) {
            html << "<tr><td>" << Escape(c.get<std::string>()) << "</td>";
            for (const auto* r : crossval) {
                html << "<td>"
                     << Format("%.3f",
                               (*r)["per_category_accuracy"].value(c.get<std::string>(), 0.0))
                     << "</td>";
            }
            html << "</tr>\n";
        }
        html << "</table>\n";

        // Confusion matrices, rows normalised (true category), unknown column dropped.
        for (std::size_t i = 0; i < crossval.size(); ++i) {
            const auto& r = *crossval[i];
            const auto& names = r["categories"];
            const auto& m = r["confusion"];
            const std::size_t n = names.size();
            std::ostringstream data;
            for (std::size_t t = 0; t < n; ++t) {
                double row = 0.0;
                for (const auto& v : m[t]) row += v.get<double>();
                for (std::size_t a = 0; a < n; ++a) {
                    data << (row > 0 ? m[t][a].get<double>() / row : 0.0) << (a + 1 < n ? " " : "");
                }
                data << "\n";
            }
            const std::string stem = "confusion_" + std::to_string(i);
            WriteText(out_dir / (stem + ".dat"), data.str());
            std::string tics = "set xtics (";
            std::string ytics = "set ytics (";
            for (std::size_t c = 0; c < n; ++c) {
                const auto q = GnuplotQuoted(names[c].get<std::string>());
                tics += (c ? ", " : "") + q + " " + std::to_string(c);
                ytics += (c ? ", " : "") + q + " " + std::to_string(c);
            }
            tics += ") rotate by -60 font ',10'\n";
            ytics += ") font ',10'\n";
            Draw(out_dir, stem,
                 "set title " +
                     GnuplotQuoted("Confusion matrix: " + Label(r) +
                                   " (rows: true category, fraction of its views)") +
                     "\n" + tics + ytics + "set yrange [" + std::to_string(n) +
                     "-0.5:-0.5]\nset xrange [-0.5:" + std::to_string(n) +
                     "-0.5]\nset xlabel 'answer'\nset ylabel 'true category'\n"
                     "set palette defined (0 'white', 0.3 '#9ecae1', 1 '#08306b')\n"
                     "set cbrange [0:1]\nset size ratio -1\nunset key",
                 "plot " + GnuplotPath((out_dir / (stem + ".dat")).string()) + " matrix with image",
                 options.gnuplot, 820, 760);
            html << "<h3>Confusion matrix: " << Escape(Label(r)) << "</h3>\n<img src=\"" << stem
                 << ".svg\">\n";
        }
    }
    html << "</body></html>\n";
    const auto index = out_dir / "index.html";
    WriteText(index, html.str());
    return index;
}

}  // namespace oe3d::evaluation
