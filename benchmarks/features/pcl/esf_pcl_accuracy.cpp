// Does our ESF recognise as well as PCL's? Both descriptors of every view of a dataset, then
// the same nearest-instance chi-squared classifier over the same object-held-out folds
// (evaluation::MakeFolds, SplitKind::kInstance): the accuracy of each, and of PCL against
// itself (two PCL runs differ, as PCL seeds from the clock). An experiment, not a test: the
// figures go to docs/results.md section 8.
//
//   oe3d_esf_pcl_accuracy DATASET [--folds 5] [--seed 1] [--ours 20000x1,5000x1,...] [--no-pcl]
// A variant AxB is A triplets, the mean histogram of ESF seeds 1..B.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "oe3d/evaluation/dataset_views.h"
#include "oe3d/evaluation/splits.h"
#include "oe3d/features/esf.h"
#include "oe3d/features/features.h"
#include "oe3d/io/cloud_file.h"
#include "oe3d/io/dataset.h"
#include "oe3d/representation/distance.h"
#include "pcl_esf_reference.h"

namespace {

using Histograms = std::vector<std::vector<float>>;

// Per view, the size cue, as log metres: "radius" the farthest point's distance from the
// centroid (one value); "sd" and "range" the standard deviations and the extents of the points
// along their three principal axes, largest first (three values). Compared by L1.
std::vector<std::vector<double>> LogSizes(const std::vector<oe3d::io::PointCloud>& clouds,
                                          const std::string& measure) {
    std::vector<std::vector<double>> sizes;
    for (const auto& cloud : clouds) {
        Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
        for (const auto& p : cloud.points) centroid += p.cast<double>();
        centroid /= static_cast<double>(cloud.points.size());
        if (measure == "keypoints") {
            // The farthest keypoint from the keypoints' centroid (default feature parameters).
            const auto view = oe3d::features::ExtractFeatures(cloud, {});
            const Eigen::RowVector3f mid = view.keypoints.colwise().mean();
            double r = 0.0;
            for (Eigen::Index k = 0; k < view.keypoints.rows(); ++k)
                r = std::max(r, double((view.keypoints.row(k) - mid).norm()));
            sizes.push_back({std::log(r)});
            continue;
        }
        if (measure == "radius") {  // the size channel's own measure
            sizes.push_back({std::log(double(oe3d::features::ViewRadius(cloud.points)))});
            continue;
        }
        Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
        for (const auto& p : cloud.points) {
            const Eigen::Vector3d d = p.cast<double>() - centroid;
            cov += d * d.transpose();
        }
        cov /= static_cast<double>(cloud.points.size());
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(cov);
        std::vector<double> out(3);
        for (int a = 0; a < 3; ++a) {
            const Eigen::Vector3d axis = eigen.eigenvectors().col(2 - a);
            if (measure == "sd") {
                out[a] = 0.5 * std::log(std::max(eigen.eigenvalues()(2 - a), 1e-12));
            } else {
                double lo = 1e300, hi = -1e300;
                for (const auto& p : cloud.points) {
                    const double t = (p.cast<double>() - centroid).dot(axis);
                    lo = std::min(lo, t);
                    hi = std::max(hi, t);
                }
                out[a] = std::log(std::max(hi - lo, 1e-6));
            }
        }
        sizes.push_back(out);
    }
    return sizes;
}

double SizeDistance(const std::vector<double>& a, const std::vector<double>& b) {
    double d = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) d += std::abs(a[i] - b[i]);
    return d;
}

double Median(std::vector<double> values) {
    if (values.empty()) return 1.0;
    std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
    return values[values.size() / 2] > 0.0 ? values[values.size() / 2] : 1.0;
}

// Nearest training instance, over the folds; per category correct / total. The distance is
// chi-squared, or with size_weight > 0 chi2 / s_h + size_weight |log r_a - log r_b| / s_r,
// each scale the median over within-category pairs of the fold's training views.
double Accuracy(const oe3d::evaluation::LabelledSet& set,
                const std::vector<std::vector<std::size_t>>& folds, const Histograms& h,
                const std::vector<std::vector<double>>& log_size, double size_weight,
                std::vector<int>& correct, std::vector<int>& total) {
    correct.assign(static_cast<std::size_t>(set.NumCategories()), 0);
    total.assign(static_cast<std::size_t>(set.NumCategories()), 0);
    int right = 0;
    for (const auto& test : folds) {
        const auto train = oe3d::evaluation::Complement(set.size(), test);
        double s_h = 1.0, s_r = 1.0;
        if (size_weight > 0.0) {
            std::vector<double> hp, rp;
            for (std::size_t a = 0; a < train.size(); ++a) {
                for (std::size_t b = a + 1; b < train.size(); ++b) {
                    if (set.category[train[a]] != set.category[train[b]]) continue;
                    hp.push_back(oe3d::representation::ChiSquared(h[train[a]], h[train[b]]));
                    rp.push_back(SizeDistance(log_size[train[a]], log_size[train[b]]));
                }
            }
            s_h = Median(std::move(hp));
            s_r = Median(std::move(rp));
        }
        for (const std::size_t t : test) {
            double best = 1e300;
            int label = -1;
            for (const std::size_t r : train) {
                double d = oe3d::representation::ChiSquared(h[t], h[r]) / s_h;
                if (size_weight > 0.0)
                    d += size_weight * SizeDistance(log_size[t], log_size[r]) / s_r;
                if (d < best) best = d, label = set.category[r];
            }
            const auto c = static_cast<std::size_t>(set.category[t]);
            ++total[c];
            if (label == set.category[t]) ++correct[c], ++right;
        }
    }
    return static_cast<double>(right) / static_cast<double>(set.size());
}

// "20000x4": 20,000 triplets, the mean of the histograms of ESF seeds 1..4.
struct Variant {
    int samples = 20000;
    int seeds = 1;
    bool smooth = false;
    std::uint64_t first_seed = 1;  // "@S": seeds S..S+B-1
    bool per_view = false;  // "r" suffix: view v uses seeds first_seed + 1000 v + ...  // "s"
                            // suffix: each 64-bin histogram convolved with (1, 2, 1) / 4
    std::string name;
};

std::vector<Variant> ParseVariants(const std::string& text) {
    std::vector<Variant> variants;
    std::size_t begin = 0;
    while (begin < text.size()) {
        const std::size_t end = std::min(text.find(',', begin), text.size());
        const std::string item = text.substr(begin, end - begin);
        Variant v;
        v.name = item;
        v.samples = std::stoi(item);
        v.smooth = item.find('s') != std::string::npos;
        v.per_view = item.find('r') != std::string::npos;
        if (const auto at = item.find('@'); at != std::string::npos) {
            v.first_seed = std::stoull(item.substr(at + 1));
        }
        if (const auto x = item.find('x'); x != std::string::npos)
            v.seeds = std::stoi(item.substr(x + 1));
        variants.push_back(v);
        begin = end + 1;
    }
    return variants;
}

// (1, 2, 1) / 4 along each of the ten 64-bin histograms (the ends reflect), so that the sum
// is kept.
void Smooth(std::vector<float>& h) {
    std::vector<float> out(h.size());
    for (std::size_t base = 0; base < h.size(); base += 64) {
        for (std::size_t b = 0; b < 64; ++b) {
            const float left = h[base + (b == 0 ? 0 : b - 1)];
            const float right = h[base + (b == 63 ? 63 : b + 1)];
            out[base + b] = 0.25f * left + 0.5f * h[base + b] + 0.25f * right;
        }
    }
    h = std::move(out);
}

int Run(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr,
                     "usage: %s DATASET [--folds N] [--seed S] [--ours 20000x1,...] [--no-pcl] "
                     "[--size-weight W,W,...] [--size-measure radius|sd|range]\n",
                     argv[0]);
        return 2;
    }
    const std::filesystem::path root = argv[1];
    int folds = 5;
    std::uint64_t seed = 1;
    bool with_pcl = true;
    std::vector<double> size_weights = {0.0};
    std::string size_measure = "radius";
    std::vector<Variant> variants = ParseVariants("20000x1");
    for (int i = 2; i < argc; ++i) {
        const std::string name = argv[i];
        if (name == "--no-pcl") {
            with_pcl = false;
        } else if (i + 1 < argc && name == "--folds") {
            folds = std::atoi(argv[++i]);
        } else if (i + 1 < argc && name == "--seed") {
            seed = std::strtoull(argv[++i], nullptr, 10);
        } else if (i + 1 < argc && name == "--size-weight") {
            size_weights.clear();
            for (std::string list = argv[++i]; !list.empty();) {
                const std::size_t comma = std::min(list.find(','), list.size());
                size_weights.push_back(std::stod(list.substr(0, comma)));
                list = comma < list.size() ? list.substr(comma + 1) : "";
            }
        } else if (i + 1 < argc && name == "--size-measure") {
            size_measure = argv[++i];
        } else if (i + 1 < argc && name == "--ours") {
            variants = ParseVariants(argv[++i]);
        } else {
            std::fprintf(stderr, "%s: unknown option %s\n", argv[0], name.c_str());
            return 2;
        }
    }
    const auto dataset = oe3d::io::LoadDataset(root);
    const auto set = oe3d::evaluation::FromDataset(dataset);
    std::vector<Histograms> histograms;
    std::vector<std::string> names;
    for (const auto& v : variants) {
        histograms.emplace_back(set.size());
        names.push_back("ours " + v.name);
    }
    if (with_pcl) {
        histograms.emplace_back(set.size());
        histograms.emplace_back(set.size());
        names.push_back("pcl");
        names.push_back("pcl reversed");
    }
    std::vector<oe3d::io::PointCloud> clouds;
    for (std::size_t v = 0; v < set.size(); ++v)
        clouds.push_back(oe3d::io::LoadCloud(set.files[v]));
    const auto log_size = LogSizes(clouds, size_measure);
    for (std::size_t v = 0; v < set.size(); ++v) {
        const auto& cloud = clouds[v];
        for (std::size_t k = 0; k < variants.size(); ++k) {
            std::vector<float>& h = histograms[k][v];
            h.assign(oe3d::features::kEsfBins, 0.0f);
            for (int s = 0; s < variants[k].seeds; ++s) {
                const std::uint64_t seed_of_view =
                    variants[k].first_seed + static_cast<std::uint64_t>(s) +
                    (variants[k].per_view ? 1000 * static_cast<std::uint64_t>(v) : 0);
                const auto esf = oe3d::features::Esf(
                    cloud, oe3d::features::EsfParams{variants[k].samples, 64, seed_of_view});
                for (int b = 0; b < oe3d::features::kEsfBins; ++b)
                    h[b] += esf[b] / static_cast<float>(variants[k].seeds);
            }
        }
        for (std::size_t k = 0; k < variants.size(); ++k) {
            if (variants[k].smooth) Smooth(histograms[k][v]);
        }
        if (with_pcl) {
            std::vector<float> xyz;
            for (const auto& p : cloud.points) xyz.insert(xyz.end(), {p.x(), p.y(), p.z()});
            histograms[variants.size()][v] = oe3d::features::pcl_reference::PclEsf(xyz).Compute();
            // A second PCL run on the reversed point order: rand() is seeded from the clock,
            // so a run within the same second would draw the same triplets.
            std::vector<float> reversed;
            for (std::size_t i = cloud.points.size(); i-- > 0;) {
                const auto& p = cloud.points[i];
                reversed.insert(reversed.end(), {p.x(), p.y(), p.z()});
            }
            histograms[variants.size() + 1][v] =
                oe3d::features::pcl_reference::PclEsf(reversed).Compute();
        }
        if (v % 200 == 0) std::fprintf(stderr, "%zu / %zu views\n", v, set.size());
    }
    const auto split =
        oe3d::evaluation::MakeFolds(set, folds, oe3d::evaluation::SplitKind::kInstance, seed);
    for (const double size_weight : size_weights) {
        std::printf("%d folds, objects held out, fold seed %llu, size weight %g\n", folds,
                    static_cast<unsigned long long>(seed), size_weight);
        std::vector<std::vector<int>> correct(histograms.size()), total(histograms.size());
        std::printf("%-14s", "category");
        for (const auto& n : names) std::printf(" %14s", n.c_str());
        std::printf("\n");
        std::vector<double> all;
        for (std::size_t k = 0; k < histograms.size(); ++k) {
            all.push_back(
                Accuracy(set, split, histograms[k], log_size, size_weight, correct[k], total[k]));
        }
        std::vector<double> without_cans(histograms.size(), 0.0);
        for (int c = 0; c < set.NumCategories(); ++c) {
            const auto i = static_cast<std::size_t>(c);
            const std::string& name = set.category_names[i];
            const bool can =
                name == "cocacola" || name == "fanta" || name == "pepsi" || name == "sprite";
            std::printf("%-14s", name.c_str());
            for (std::size_t k = 0; k < histograms.size(); ++k) {
                const double a = static_cast<double>(correct[k][i]) / total[k][i];
                std::printf(" %14.3f", a);
                if (!can) without_cans[k] += a / 16.0;
            }
            std::printf("\n");
        }
        std::printf("%-14s", "16 w/o cans");
        for (const double a : without_cans) std::printf(" %14.4f", a);
        std::printf("\n%-14s", "all");
        for (const double a : all) std::printf(" %14.4f", a);
        std::printf("\n\n");
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        return Run(argc, argv);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
        return 1;
    }
}
