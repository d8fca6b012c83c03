// esf: the Ensemble of Shape Functions (Wohlkinger and Vincze, ROBIO 2011; features/esf.h) as a
// method of its own, with the agent's instance-based learner: an object is its view's 640-bin
// global ESF histogram (ViewFeatures::esf), compared by params.distance (chi-squared by
// default), the nearest instance deciding. It learns nothing beyond the stored histograms,
// which its caches hold, so it recognizes without the instances' features.
#include <string>

#include "methods.h"
#include "oe3d/core/error.h"
#include "oe3d/core/parallel.h"
#include "oe3d/features/esf.h"
#include "oe3d/representation/distance.h"
#include "persistence.h"
#include "word_histograms.h"

namespace oe3d::representation::detail {
namespace {

constexpr std::uint32_t kEsfVersion = 1;       // SaveState, tag OEES
constexpr std::uint32_t kEsfCacheVersion = 1;  // SaveDerived, tag OEEC

// InvalidInput unless `esf` is a finite kEsfBins histogram.
void CheckEsf(const Vector& esf, const std::string& what) {
    if (esf.size() != features::kEsfBins) {
        throw InvalidInput("method esf: " + what + " has " + std::to_string(esf.size()) +
                           " ESF bins, expected " + std::to_string(features::kEsfBins) +
                           " (extract its features with FeatureParams::esf on: "
                           "learning::AgentParams::Extraction())");
    }
    if (!BinsInUnitRange(Span(esf))) {
        throw InvalidInput("method esf: " + what + " has ESF bins outside [0, 1]");
    }
}

class Esf final : public Method {
  public:
    explicit Esf(const MethodParams& params) : Method(params) {}

  private:
    void Learn(int category, std::span<const features::ViewFeatures> views) override {
        for (const auto& view : views) CheckEsf(view.esf, "a view");
        if (category == NumCategories()) histograms_.emplace_back();
        for (const auto& view : views) histograms_[category].push_back(view.esf);
    }

    void Unlearn(int category) override { histograms_.erase(histograms_.begin() + category); }

    std::vector<std::vector<double>> Compare(const features::ViewFeatures& target) const override {
        CheckEsf(target.esf, "the target");
        std::vector<std::vector<double>> result(histograms_.size());
        ParallelFor(histograms_.size(), Threads(), [&](std::size_t c) {
            result[c].resize(histograms_[c].size());
            for (std::size_t i = 0; i < histograms_[c].size(); ++i) {
                result[c][i] =
                    HistogramDistance(params().distance, Span(target.esf), Span(histograms_[c][i]));
            }
        });
        return result;
    }

    void SaveState(ByteWriter& out) const override { out.Header("OEES", kEsfVersion); }

    void LoadState(ByteReader& in) override {
        in.ExpectHeader("OEES", kEsfVersion);
        histograms_.clear();
        for (const auto& category : instances()) {
            if (category.empty()) in.Fail("a category without instances");
            histograms_.emplace_back();
            for (const auto& view : category) {
                if (view.esf.size() != features::kEsfBins || !BinsInUnitRange(Span(view.esf))) {
                    in.Fail("an instance without a valid ESF histogram");
                }
                histograms_.back().push_back(view.esf);
            }
        }
    }

    void SaveDerived(ByteWriter& out) const override {
        out.Header("OEEC", kEsfCacheVersion);
        out.Put<std::uint64_t>(histograms_.size());
        for (const auto& category : histograms_) PutList(out, category);
    }

    bool LoadDerived(ByteReader& state, const CachesSource& caches_source,
                     std::span<const int> counts) override {
        state.ExpectHeader("OEES", kEsfVersion);
        ByteReader& caches = caches_source();
        caches.ExpectHeader("OEEC", kEsfCacheVersion);
        if (caches.Get<std::uint64_t>() != counts.size()) caches.Fail("caches of other categories");
        std::vector<std::vector<Vector>> histograms(counts.size());
        for (std::size_t c = 0; c < counts.size(); ++c) {
            histograms[c] = GetList<Vector>(caches);
            if (histograms[c].size() != static_cast<std::size_t>(counts[c])) {
                caches.Fail("caches of other instances");
            }
            for (const auto& esf : histograms[c]) {
                if (esf.size() != features::kEsfBins || !BinsInUnitRange(Span(esf))) {
                    caches.Fail("a stored ESF histogram is not one");
                }
            }
        }
        histograms_ = std::move(histograms);
        return true;
    }

    bool Fits(const features::ViewFeatures& view) const override {
        return view.esf.size() == features::kEsfBins;
    }
    // Learning reads only the new views; a stored histogram is its view's description.
    std::vector<int> ReadsToLearn(int /*category*/) const override { return {}; }
    bool ComparesStored() const override { return true; }
    bool LearnsLocally() const override { return true; }
    void StoredPairDistances(int category, std::span<const std::pair<int, int>> pairs,
                             std::span<double> out) const override {
        const auto& stored = histograms_[category];
        for (std::size_t p = 0; p < pairs.size(); ++p) {
            out[p] = HistogramDistance(params().distance, Span(stored[pairs[p].first]),
                                       Span(stored[pairs[p].second]));
        }
    }

    // histograms_[c][i] Dim: (kEsfBins): instance i of category c (its ViewFeatures::esf).
    std::vector<std::vector<Vector>> histograms_;
};

}  // namespace

std::unique_ptr<Method> CreateEsf(const MethodParams& params, const FeatureMatrix* /*pool*/) {
    return std::make_unique<Esf>(params);
}

}  // namespace oe3d::representation::detail
