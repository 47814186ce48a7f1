// mcvr-server eval VOLUME --out DIR: speed against accuracy. Every method
// renders the same views of the same volume; each image is compared with the
// exact image (core/reference/reference_image.h) in gray levels of Eq. 15,
// and DIR/results.csv gets one row per method, parameter, sample count and
// view. bench/plot_eval.py draws the charts from it.
//
// bias_z, for the Monte Carlo methods: over the n pixels that expect at
// least kSignalSamples samples (M p >= 20, where the binomial count is close
// to normal), z = (I - p) / sqrt(p (1 - p) / M) per pixel and
// bias_z = sum z / sqrt(n). Were the pixels independent, it would be N(0, 1)
// for an unbiased renderer; the multinomial counts are negatively
// correlated, which only shrinks it. |bias_z| well above 3 is a bias. It is
// left empty when no pixel expects that many samples.
//
// --mode shaded|depth measures the weighted estimators of CONVENTIONS.md
// instead, against the numerically integrated reference of
// core/shading/shaded_axis_reference.h (axis views only): rms_gray over
// every pixel and channel, predicted_rms_gray and the z-scores from that
// reference's moments, for mc, qmc and hybrid clouds with normals.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <set>
#include <sstream>

#include "cli/command_options.h"
#include "cli/shading_options.h"
#include "core/image/image_io.h"
#include "core/image/image_metrics.h"
#include "core/reference/fourier_projector.h"
#include "core/reference/ray_caster.h"
#include "core/reference/reference_image.h"
#include "core/reference/siddon_projector.h"
#include "core/render/coarse_projection.h"
#include "core/render/film.h"
#include "core/render/residual_film.h"
#include "core/sampling/residual_preprocess.h"
#include "core/sampling/residual_source.h"
#include "core/shading/display_brightness.h"
#include "core/shading/normal_pass.h"
#include "core/shading/shaded_axis_reference.h"
#include "core/util/error.h"
#include "core/util/parallel.h"
#include "core/util/parse.h"
#include "core/util/progress_bar.h"
#include "core/util/split_text.h"
#include "eval/chart_script.h"
#include "eval/eval_commands.h"
#include "eval/plastimatch_peer.h"

namespace mcvr {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr double kSignalSamples = 20.0;
constexpr const char* kMethods[] = {"mc",      "qmc",    "hybrid", "residual",
                                    "raycast", "siddon", "fvr",    "plastimatch"};

double secondsOf(const std::function<void()>& f) {
    const auto start = Clock::now();
    f();
    return std::chrono::duration<double>(Clock::now() - start).count();
}

/// The median wall time of `repeat` runs (a shared machine is noisy).
double medianSeconds(int repeat, const std::function<void()>& f) {
    std::vector<double> t;
    for (int r = 0; r < repeat; ++r) t.push_back(secondsOf(f));
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

// The non-empty parts of a list option ("mc,,qmc," is "mc,qmc").
std::vector<std::string> listItems(const std::string& text, char separator) {
    std::vector<std::string> parts = splitText(text, std::string(1, separator));
    std::erase(parts, std::string());
    return parts;
}

std::string number(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.6g", v);
    return text;
}

struct Settings {
    ImageSize size;
    double brightness = kDefaultBrightness;
    KernelType kernel = KernelType::Tent;
    int repeat = 3;
    uint64_t seed = kDefaultSeed;
    std::vector<uint64_t> counts;
    std::vector<int> residualFactors;  ///< K of the residual clouds
    std::vector<double> steps;
    std::vector<FourierFilter> filters;
    FourierOptions fourier;
    NumericalImageOptions numerical;
    std::set<std::string> methods;
    ShadingRequest shading;  ///< X-ray, or the weighted image to measure
    int referenceNodes = 3;  ///< Gauss-Legendre nodes per piece of the weighted reference
    bool images = false;
    bool weighted() const { return shading.mode != RenderMode::XRay; }
    fs::path out;
};

struct EvalView {
    std::string name;
    Camera camera;
    ReferenceImage reference;    ///< X-ray mode
    WeightedReference weighted;  ///< shaded and depth modes
};

struct Row {
    std::string method, parameter;
    std::optional<uint64_t> samples;
    std::string view;
    double preprocessSeconds = 0.0, renderSeconds = 0.0, rmsGray = 0.0, maxGray = 0.0;
    std::optional<double> biasZ, predictedRms;
    std::string note;
};

Row newRow(std::string method, std::string parameter, std::optional<uint64_t> samples = {}) {
    Row r;
    r.method = std::move(method);
    r.parameter = std::move(parameter);
    r.samples = samples;
    return r;
}

void writeCsv(const fs::path& path, const std::vector<Row>& rows) {
    std::ofstream out(path);
    out << "method,parameter,samples,view,preprocess_s,render_s,rms_gray,bias_z,"
           "predicted_rms_gray,max_abs_gray,note\n";
    for (const Row& r : rows) {
        out << r.method << ',' << r.parameter << ','
            << (r.samples ? std::to_string(*r.samples) : "") << ',' << r.view << ','
            << number(r.preprocessSeconds) << ',' << number(r.renderSeconds) << ','
            << number(r.rmsGray) << ',' << (r.biasZ ? number(*r.biasZ) : "") << ','
            << (r.predictedRms ? number(*r.predictedRms) : "") << ',' << number(r.maxGray) << ','
            << r.note << '\n';
    }
    if (!out) throw Error("cannot write " + path.string());
}

/// Runs the methods one after the other and collects their rows.
class Evaluation {
  public:
    /// `hounsfield`: the Hounsfield units behind `volume` where plastimatch
    /// maps them itself (plastimatchMapsHu), for the peer.
    Evaluation(const Settings& settings, InMemoryVolume& volume, std::vector<EvalView> views,
               const InMemoryVolume* hounsfield)
        : s_(settings),
          volume_(volume),
          hounsfield_(hounsfield),
          views_(std::move(views)),
          bar_("eval") {
        for (const std::string& m : s_.methods) total_ += rowsPerView(m) * int(views_.size());
    }

    void run() {
        for (const char* m : {"mc", "qmc", "hybrid"})
            if (s_.methods.count(m)) runSampler(parseMethod(m));
        if (s_.methods.count("residual")) runResidual();
        if (s_.methods.count("raycast")) runRayCast();
        if (s_.methods.count("siddon")) runSiddon();
        if (s_.methods.count("fvr")) runFourier();
        if (s_.methods.count("plastimatch")) runPlastimatch();
        bar_.finish();
    }

    const std::vector<Row>& rows() const { return rows_; }

  private:
    int rowsPerView(const std::string& method) const {
        if (method == "raycast") return int(s_.steps.size());
        if (method == "siddon") return 1;
        if (method == "fvr") return int(s_.filters.size());
        if (method == "plastimatch") return 2;
        if (method == "residual") return int(s_.counts.size() * s_.residualFactors.size());
        return int(s_.counts.size());
    }

    void add(Row row, const EvalView& view, std::span<const float> image, bool monteCarlo) {
        const std::vector<double>& ref = view.reference.intensity;
        row.view = view.name;
        row.rmsGray = rmsDifferenceGray(image, ref, s_.size, s_.brightness);
        const double gray = grayScale(s_.size, s_.brightness);
        for (size_t i = 0; i < ref.size(); ++i)
            row.maxGray = std::max(row.maxGray, std::abs(double(image[i]) - ref[i]) * gray);
        if (monteCarlo) {
            row.predictedRms = predictedRmsGray(ref, s_.size, *row.samples, s_.brightness);
            row.biasZ = biasZ(image, ref, *row.samples);
        }
        if (s_.images) writeRowImage(row, image);
        bar_.update(double(rows_.size() + 1) / std::max(1, total_),
                    row.method + " " + row.parameter + " " + row.view);
        rows_.push_back(std::move(row));
    }

    static std::optional<double> biasZ(std::span<const float> image, const std::vector<double>& ref,
                                       uint64_t m) {
        const std::vector<double> z = zScores(image, ref, m);
        double sum = 0.0;
        int64_t n = 0;
        for (size_t i = 0; i < z.size(); ++i)
            if (ref[i] * double(m) >= kSignalSamples) sum += z[i], ++n;
        if (n == 0) return std::nullopt;
        return sum / std::sqrt(double(n));
    }

    void writeRowImage(const Row& row, std::span<const float> image) const {
        const fs::path dir = s_.out / "images";
        fs::create_directories(dir);
        std::string name = row.view + "_" + row.method + "_" + row.parameter;
        if (row.samples) name += "_" + std::to_string(*row.samples);
        std::replace(name.begin(), name.end(), '=', '-');
        writeImage8((dir / (name + ".png")).string(), quantize(image, s_.size, s_.brightness),
                    s_.size);
    }

    void add(Row row, const EvalView& view, const std::vector<double>& image) {
        const std::vector<float> f(image.begin(), image.end());
        add(std::move(row), view, f, false);
    }

    PreprocessOptions samplingOptions(SamplingMethod method, uint64_t samples) const {
        PreprocessOptions o;
        o.method = method;
        o.kernel = s_.kernel;
        o.seed = s_.seed;
        o.samples = roundedSampleCount(method, samples);
        o.slabBytes = size_t(volume_.info().voxelCount()) * 16 + (size_t(1) << 20);
        return o;
    }

    /// Monte Carlo: one cloud of the largest count, whose prefixes are
    /// unbiased clouds of every smaller one. QMC and hybrid clouds have
    /// 2^m - 1 samples and their prefixes are not the smaller clouds: one
    /// preprocessing per count, each timed.
    void runSampler(SamplingMethod method) {
        const std::string name = methodName(method);
        const std::string parameter = "kernel=" + kernelName(s_.kernel);
        std::optional<PointCloud> shared;
        double sharedSeconds = 0.0;
        if (method == SamplingMethod::MonteCarlo)
            sharedSeconds = secondsOf([&] { shared.emplace(sampled(method, s_.counts.back())); });
        for (uint64_t requested : s_.counts) {
            std::optional<PointCloud> own;
            double seconds = sharedSeconds;
            if (!shared) seconds = secondsOf([&] { own.emplace(sampled(method, requested)); });
            const PointCloud& cloud = shared ? *shared : *own;
            const uint64_t m = std::min(cloud.size(), roundedSampleCount(method, requested));
            for (const EvalView& view : views_) {
                Film film(cloud.header(),
                          {s_.size, s_.shading.mode, s_.shading.scene, s_.brightness});
                Row row = newRow(name, parameter, m);
                row.preprocessSeconds = seconds;
                row.renderSeconds = medianSeconds(s_.repeat, [&] {
                    film.reset();
                    film.addSamples(cloud, 0, m, view.camera);
                });
                if (shared) row.note = "prefix of one " + formatCount(cloud.size()) + " cloud";
                if (s_.weighted())
                    addWeighted(std::move(row), view, film.intensity());
                else
                    add(std::move(row), view, film.intensity(), true);
            }
        }
    }

    /// A cloud of the method, with the normals shaded and depth-cued images
    /// need (their time is part of the preprocessing).
    PointCloud sampled(SamplingMethod method, uint64_t samples) {
        PointCloud cloud = preprocess(volume_, samplingOptions(method, samples));
        if (s_.weighted()) addNormals(cloud, volume_);
        return cloud;
    }

    /// Residual clouds: for each factor one Monte Carlo cloud of the
    /// largest count in chunks of 4K (so that every prefix holds both signs
    /// in proportion), whose prefixes are the smaller ones. A render is the
    /// view's coarse projection plus the splats of the prefix, as for a new
    /// view; the prediction and bias_z come from the exact images of the
    /// residual's two parts.
    void runResidual() {
        for (int factor : s_.residualFactors) {
            PreprocessOptions options =
                samplingOptions(SamplingMethod::MonteCarlo, s_.counts.back());
            options.chunkSamples = 4096;
            std::optional<ResidualCloud> rc;
            const double seconds =
                secondsOf([&] { rc.emplace(preprocessResidual(volume_, options, factor)); });
            std::vector<ResidualParts> parts;
            for (const EvalView& view : views_) parts.push_back(residualParts(*rc, view.camera));
            for (uint64_t requested : s_.counts)
                for (size_t v = 0; v < views_.size(); ++v)
                    addResidual(*rc, seconds, std::min(rc->cloud.size(), requested), views_[v],
                                parts[v]);
        }
    }

    /// The exact images of a residual cloud's positive and negative parts,
    /// each over its own mass.
    struct ResidualParts {
        std::vector<double> positive, negative;
    };

    ResidualParts residualParts(const ResidualCloud& rc, const Camera& camera) {
        const auto part = [&](int sign) {
            ResidualSource source(volume_, rc.coarse, sign);
            return referenceImage(*readAll(source), KernelType::Tent, camera, s_.numerical)
                .intensity;
        };
        return {part(1), part(-1)};
    }

    void addResidual(const ResidualCloud& rc, double seconds, uint64_t m, const EvalView& view,
                     const ResidualParts& parts) {
        const CloudHeader& header = rc.cloud.header();
        Row row = newRow("residual", "K=" + std::to_string(header.residual->factor), m);
        row.preprocessSeconds = seconds;
        std::optional<ResidualFilm> film;
        row.renderSeconds = medianSeconds(s_.repeat, [&] {
            film.emplace(header, FilmSettings{s_.size, RenderMode::XRay, {}, s_.brightness},
                         coarseProjection(rc.coarse, header, view.camera));
            film->addSamples(rc.cloud, 0, m, view.camera);
        });
        row.note = "prefix of one " + formatCount(rc.cloud.size()) +
                   " cloud; render includes the coarse projection";
        const std::vector<float> image = film->intensity();
        residualStatistics(row, header, image, view.reference.intensity, parts);
        add(std::move(row), view, image, false);
    }

    /// predicted_rms_gray and bias_z of a residual image, as for plain
    /// Monte Carlo: per pixel the variance (D+/F)^2 p+(1 - p+)/m+ +
    /// (D-/F)^2 p-(1 - p-)/m-, over the pixels that expect kSignalSamples.
    void residualStatistics(Row& row, const CloudHeader& header, std::span<const float> image,
                            const std::vector<double>& ref, const ResidualParts& parts) const {
        const ResidualFields& r = *header.residual;
        const SignedCounts n = residualPrefixCounts(header, *row.samples);
        const double wp = r.positiveMass / r.densityMass, wm = r.negativeMass / r.densityMass;
        const auto term = [](double w, double p, uint64_t count) {
            if (w == 0.0) return 0.0;
            if (count == 0) return std::numeric_limits<double>::infinity();
            return w * w * p * (1.0 - p) / double(count);
        };
        double variance = 0.0, zSum = 0.0;
        int64_t zCount = 0;
        for (size_t i = 0; i < ref.size(); ++i) {
            const double p = parts.positive[i], q = parts.negative[i];
            const double v = term(wp, p, n.positive) + term(wm, q, n.negative);
            variance += v;
            if (p * double(n.positive) + q * double(n.negative) >= kSignalSamples && v > 0.0 &&
                std::isfinite(v))
                zSum += (double(image[i]) - ref[i]) / std::sqrt(v), ++zCount;
        }
        row.predictedRms =
            std::sqrt(variance / double(ref.size())) * grayScale(s_.size, s_.brightness);
        if (zCount > 0) row.biasZ = zSum / std::sqrt(double(zCount));
    }

    /// Adds the row of a shaded or depth-cued image of row.samples samples,
    /// measured against the view's integrated reference.
    void addWeighted(Row row, const EvalView& view, const std::vector<float>& image) {
        const uint64_t m = *row.samples;
        const WeightedReference& ref = view.weighted;
        const double gray = grayScale(s_.size, s_.brightness);
        double err2 = 0.0, var = 0.0, zSum = 0.0;
        int64_t zCount = 0;
        for (size_t i = 0; i < image.size(); ++i) {
            const double d = double(image[i]) - ref.mean[i], v = ref.variance(i, double(m));
            err2 += d * d;
            var += v;
            row.maxGray = std::max(row.maxGray, std::abs(d) * gray);
            if (ref.mean[i] * double(m) >= kSignalSamples && v > 0.0)
                zSum += d / std::sqrt(v), ++zCount;
        }
        const double n = double(image.size());
        row.view = view.name;
        row.rmsGray = std::sqrt(err2 / n) * gray;
        row.predictedRms = std::sqrt(var / n) * gray;
        if (zCount > 0) row.biasZ = zSum / std::sqrt(double(zCount));
        row.note += std::string(row.note.empty() ? "" : "; ") + renderModeName(s_.shading.mode);
        bar_.update(double(rows_.size() + 1) / std::max(1, total_),
                    row.method + " " + row.parameter + " " + row.view);
        rows_.push_back(std::move(row));
    }

    void runRayCast() {
        std::optional<ReconstructedDensity> density;
        const double seconds = secondsOf([&] { density.emplace(volume_, KernelType::Tent); });
        for (double step : s_.steps)
            for (const EvalView& view : views_) {
                BaselineImage image;
                Row row = newRow("raycast", "step=" + number(step));
                row.preprocessSeconds = seconds;
                row.renderSeconds = medianSeconds(
                    s_.repeat, [&] { image = rayCastImage(*density, view.camera, {step}); });
                row.samples = image.samples;
                row.note = "trilinear; one ray per pixel";
                add(std::move(row), view, image.intensity);
            }
    }

    void runSiddon() {
        std::optional<ReconstructedDensity> density;
        const double seconds = secondsOf([&] { density.emplace(volume_, KernelType::Box); });
        for (const EvalView& view : views_) {
            BaselineImage image;
            Row row = newRow("siddon", "kernel=box");
            row.preprocessSeconds = seconds;
            row.renderSeconds =
                medianSeconds(s_.repeat, [&] { image = siddonImage(*density, view.camera); });
            row.samples = image.samples;
            row.note = "exact box-kernel path; one ray per pixel";
            add(std::move(row), view, image.intensity);
        }
    }

    void runFourier() {
        for (FourierFilter filter : s_.filters) {
            FourierOptions options = s_.fourier;
            options.filter = filter;
            std::optional<FourierProjector> projector;
            const double seconds =
                secondsOf([&] { projector.emplace(volume_, s_.kernel, options); });
            for (const EvalView& view : views_) {
                BaselineImage image;
                Row row = newRow("fvr", fourierFilterName(filter));
                row.preprocessSeconds = seconds;
                row.renderSeconds =
                    medianSeconds(s_.repeat, [&] { image = projector->project(view.camera); });
                row.samples = image.samples;
                row.note = "padding " + std::to_string(options.padding) + "; " +
                           std::to_string(options.folds) + " folds";
                add(std::move(row), view, image.intensity);
            }
        }
    }

    void runPlastimatch() {
        if (!PlastimatchPeer::available()) {
            bar_.finish();
            std::fprintf(stderr,
                         "note: plastimatch is not on PATH, so the external peer is skipped "
                         "(Debian: apt-get install plastimatch)\n");
            total_ -= rowsPerView("plastimatch") * int(views_.size());
            return;
        }
        std::optional<PlastimatchPeer> peer;
        const double seconds =
            secondsOf([&] { peer.emplace(volume_, s_.out / "plastimatch", hounsfield_); });
        for (const char* algorithm : {"exact", "uniform"})
            for (const EvalView& view : views_) {
                std::vector<double> image;
                Row row = newRow("plastimatch", algorithm);
                row.preprocessSeconds = seconds;
                row.renderSeconds =
                    medianSeconds(s_.repeat, [&] { image = peer->render(view.camera, algorithm); });
                row.note = "wall time of the process; includes reading the volume file";
                if (hounsfield_) row.note += "; HU mapped by plastimatch (-P preprocess)";
                add(std::move(row), view, image);
            }
    }

    const Settings& s_;
    InMemoryVolume& volume_;
    const InMemoryVolume* hounsfield_;
    std::vector<EvalView> views_;
    std::vector<Row> rows_;
    ProgressBar bar_;
    int total_ = 0;
};

// The Hounsfield units behind a volume mapped by --density hu: its values
// after the mapping's rescale.
std::unique_ptr<InMemoryVolume> hounsfieldUnits(const VolumeInfo& info, std::vector<float> values) {
    for (float& v : values) v = float(info.density.rescale.apply(double(v)));
    VolumeInfo plain = info;
    plain.density = {};
    return std::make_unique<InMemoryVolume>(plain, std::move(values));
}

std::set<std::string> parseMethods(const std::string& text) {
    std::set<std::string> methods;
    for (const std::string& m : listItems(text, ',')) {
        if (std::find_if(std::begin(kMethods), std::end(kMethods),
                         [&](const char* k) { return m == k; }) == std::end(kMethods))
            throw ArgumentError("--methods: unknown method '" + m +
                                "'; expected a list of mc, qmc, hybrid, residual, raycast, siddon, "
                                "fvr, plastimatch");
        methods.insert(m);
    }
    if (methods.empty()) throw ArgumentError("--methods: name at least one method");
    return methods;
}

std::vector<int> residualFactors(const std::string& text) {
    std::vector<int> factors;
    for (const std::string& k : listItems(text, ',')) {
        const int factor = int(parseInteger(k, "--residual-factors", 2, 8));
        if (factor != 2 && factor != 4 && factor != 8)
            throw ArgumentError("--residual-factors: " + k + " is not 2, 4 or 8");
        factors.push_back(factor);
    }
    if (factors.empty()) throw ArgumentError("--residual-factors: give at least one of 2, 4, 8");
    return factors;
}

std::vector<ViewParams> parseViews(const std::string& text) {
    std::vector<ViewParams> views;
    for (const std::string& item : listItems(text, ';')) {
        const auto parts = listItems(item, ',');
        if (parts.size() != 2)
            throw ArgumentError("--views: '" + item +
                                "' is not AZIMUTH,ELEVATION; separate views with ';', e.g. "
                                "\"30,20;0,0\"");
        ViewParams v;
        v.azimuthDeg = parseNumber(parts[0], "--views");
        v.elevationDeg = parseNumber(parts[1], "--views");
        views.push_back(v);
    }
    if (views.empty()) throw ArgumentError("--views: give at least one AZIMUTH,ELEVATION");
    return views;
}

std::string viewName(const ViewParams& v) {
    return "az" + number(v.azimuthDeg) + "_el" + number(v.elevationDeg);
}

Settings parseSettings(const ArgParser& args) {
    Settings s;
    s.out = args.get("out");
    s.size = sizeOption(args);
    s.brightness = brightnessOption(args);
    s.kernel = parseKernel(args.get("kernel"));
    s.repeat = int(parseInteger(args.get("repeat"), "--repeat", 1, 1000));
    s.seed = uint64_t(parseInteger(args.get("seed"), "--seed", 0, INT64_MAX));
    for (const std::string& c : listItems(args.get("samples"), ','))
        s.counts.push_back(parseCount(c, "--samples"));
    std::sort(s.counts.begin(), s.counts.end());
    s.counts.erase(std::unique(s.counts.begin(), s.counts.end()), s.counts.end());
    for (const std::string& t : listItems(args.get("steps"), ','))
        s.steps.push_back(parseNumber(t, "--steps"));
    for (const std::string& f : listItems(args.get("filters"), ','))
        s.filters.push_back(parseFourierFilter(f));
    s.fourier.padding = int(parseInteger(args.get("padding"), "--padding", 1, 4));
    s.numerical.subpixels = int(parseInteger(args.get("subpixels"), "--subpixels", 1, 64));
    s.methods = parseMethods(args.get("methods"));
    s.residualFactors = residualFactors(args.get("residual-factors"));
    if (s.methods.count("residual") && s.kernel != KernelType::Tent)
        throw ArgumentError(
            "--methods residual: residual clouds are drawn with the tent kernel "
            "only; use --kernel tent or leave residual out");
    s.images = args.has("images");
    s.shading = shadingOptions(args);
    s.referenceNodes = int(parseInteger(args.get("reference-nodes"), "--reference-nodes", 1, 8));
    if (s.weighted()) {
        for (const std::string& m : s.methods)
            if (m != "mc" && m != "qmc" && m != "hybrid")
                throw ArgumentError("--mode " + renderModeName(s.shading.mode) + ": method '" + m +
                                    "' makes X-ray images only; use --methods mc,qmc,hybrid");
        if (args.has("surface-enhance"))
            throw ArgumentError(
                "--surface-enhance: eval has no reference for surface-enhanced "
                "images; leave it out");
        if (s.images) throw ArgumentError("--images: eval writes X-ray images only");
        // As render does: an evenly spread image at the gray levels of its X-ray image.
        if (!args.has("brightness"))
            s.brightness = defaultBrightness(s.shading.mode, s.shading.scene);
    }
    if (s.counts.empty() && (s.methods.count("mc") || s.methods.count("qmc") ||
                             s.methods.count("hybrid") || s.methods.count("residual")))
        throw ArgumentError("--samples: give at least one sample count");
    return s;
}

/// The integrated reference of a shaded or depth view; with `check`, also
/// the one with a node fewer per piece, whose distance from it bounds the
/// reference's own error from above (the rule converges as nodes grow).
WeightedReference weightedReference(const Settings& s, const InMemoryVolume& volume,
                                    const Camera& camera, const ViewParams& p, bool check) {
    const auto integrate = [&](int nodes) {
        return shadedAxisImage(volume, s.kernel, camera, s.shading.scene,
                               renderModeChannels(s.shading.mode), nodes);
    };
    WeightedReference reference;
    const double seconds = secondsOf([&] { reference = integrate(s.referenceNodes); });
    std::printf("reference    %-12s %s, numerically integrated (%d nodes a piece) in %.2f s\n",
                viewName(p).c_str(), renderModeName(s.shading.mode).c_str(), s.referenceNodes,
                seconds);
    if (check && s.referenceNodes > 1) {
        const WeightedReference coarser = integrate(s.referenceNodes - 1);
        double d2 = 0.0;
        for (size_t i = 0; i < reference.mean.size(); ++i)
            d2 += (reference.mean[i] - coarser.mean[i]) * (reference.mean[i] - coarser.mean[i]);
        std::printf(
            "             with %d nodes a piece it differs by %.4f gray levels RMS\n",
            s.referenceNodes - 1,
            std::sqrt(d2 / double(reference.mean.size())) * grayScale(s.size, s.brightness));
    }
    return reference;
}

std::vector<EvalView> makeViews(const Settings& s, const InMemoryVolume& volume,
                                const std::vector<ViewParams>& params, bool check) {
    std::vector<EvalView> views;
    for (const ViewParams& p : params) {
        const Camera camera(volume.info(), p, s.size);
        if (s.weighted()) {
            views.push_back(
                {viewName(p), camera, {}, weightedReference(s, volume, camera, p, check)});
            continue;
        }
        ReferenceImage reference;
        const double seconds =
            secondsOf([&] { reference = referenceImage(volume, s.kernel, camera, s.numerical); });
        std::printf("reference    %-12s %s in %.2f s\n", viewName(p).c_str(),
                    reference.closedForm ? "closed form" : "numerical integrator", seconds);
        if (reference.closedForm && check) {
            const auto numeric = numericalImage(volume, s.kernel, camera, s.numerical);
            const std::vector<float> f(numeric.begin(), numeric.end());
            std::printf(
                "             numerical integrator (%dx%d rays a pixel, %s) on this view: "
                "%.5f gray levels RMS from the closed form\n",
                s.numerical.subpixels, s.numerical.subpixels,
                numericalImageExtrapolates(s.kernel, camera, s.numerical)
                    ? "extrapolated"
                    : "plain: tent axis views are not extrapolated",
                rmsDifferenceGray(f, reference.intensity, s.size, s.brightness));
        }
        if (s.images) {
            fs::create_directories(s.out / "images");
            const std::vector<float> f(reference.intensity.begin(), reference.intensity.end());
            const std::string base = (s.out / "images" / (viewName(p) + "_reference")).string();
            writeImage8(base + ".png", quantize(f, s.size, s.brightness), s.size);
            writeImageFloat(base + ".exr", f, s.size);
        }
        views.push_back({viewName(p), camera, std::move(reference), {}});
    }
    return views;
}

void printSummary(const std::vector<Row>& rows) {
    std::printf("\n%-12s %-14s %10s %-12s %10s %10s %9s %8s\n", "method", "parameter", "samples",
                "view", "prep_s", "render_s", "rms_gray", "bias_z");
    for (const Row& r : rows)
        std::printf("%-12s %-14s %10s %-12s %10.4f %10.4f %9.4f %8s\n", r.method.c_str(),
                    r.parameter.c_str(), r.samples ? std::to_string(*r.samples).c_str() : "",
                    r.view.c_str(), r.preprocessSeconds, r.renderSeconds, r.rmsGray,
                    r.biasZ ? number(*r.biasZ).c_str() : "");
}

void addEvalOptions(ArgParser& args) {
    args.positional("VOLUME", "a volume (see preprocess --help)");
    args.options({
        {"out", "DIR", "folder for results.csv, the charts and --images"},
        {"size", "WxH", "image size in pixels", "256x256"},
        {"views", "AZ,EL;AZ,EL", "orthographic views (quote the ';')", "30,20;0,0"},
        {"methods", "LIST",
         "comma-separated: mc, qmc, hybrid, residual, raycast, siddon, fvr, plastimatch",
         "mc,qmc,hybrid,residual,raycast,siddon,fvr,plastimatch"},
        {"samples", "LIST", "sample counts of the Monte Carlo methods", "64K,256K,1M,4M,16M"},
        {"residual-factors", "LIST", "coarse factors K of the residual clouds (2, 4, 8)", "2,4"},
        {"steps", "LIST", "ray-casting steps in voxels", "4,2,1,0.5,0.25"},
        {"filters", "LIST", "Fourier resampling filters", "nearest,trilinear,cubic,lanczos"},
        {"padding", "P", "zero padding of the Fourier volume rendering", "2"},
        {"kernel", "tent|box|bspline", "reconstruction kernel of the exact image", "tent"},
        {"subpixels", "N", "rays per pixel side of the numerical reference", "4"},
        {"seed", "N", "random seed of the samplers", std::to_string(kDefaultSeed)},
        {"repeat", "N", "repetitions of each render; the median is reported", "3"},
    });
    addBrightnessOption(args);
    addShadingOptions(args);
    args.option("reference-nodes", "N",
                "Gauss-Legendre nodes per piece of each axis of the shaded and depth reference "
                "(its time grows as N^3)",
                "3");
    args.flag("images", "also write every image (Eq. 15 PNG) to DIR/images");
    args.flag("no-plot", "do not draw the charts");
    args.flag("no-reference-check",
              "skip checking the reference: the numerical integrator against the closed form on "
              "axis views, or the shaded reference against one with a node fewer");
    addVolumeOptions(args);
}

}  // namespace

int runEval(int argc, char** argv) {
    ArgParser args(
        "mcvr-server eval VOLUME --out DIR [options]",
        "Renders the same views with every method and writes DIR/results.csv: one row per\n"
        "method, parameter, sample count and view with the preprocessing and median render\n"
        "times and the RMS error in gray levels of Eq. 15 against the exact image (closed form\n"
        "for axis views, the numerical integrator otherwise). residual is a Monte Carlo cloud\n"
        "of the residual against a coarse grid of each --residual-factors K, its image the\n"
        "grid's exact projection plus the signed samples. bias_z (Monte Carlo methods) is\n"
        "sum z / sqrt(n) over the n pixels expecting at least 20 samples, z the per-pixel\n"
        "z-score: about N(0, 1) when unbiased (empty if no pixel qualifies). --mode shaded or\n"
        "depth measures those images of mc, qmc and hybrid clouds (with normals) instead,\n"
        "against a numerically integrated reference (axis views only). Then draws\n"
        "DIR/error_vs_time.png and DIR/error_vs_samples.png with bench/plot_eval.py when\n"
        "matplotlib is available.");
    addEvalOptions(args);
    if (!args.parse(argc, argv)) return 0;
    if (!args.has("out")) throw ArgumentError("--out DIR is required");

    const Settings settings = parseSettings(args);
    fs::create_directories(settings.out);
    auto file = openVolume(args.positionalValue(0), volumeOptions(args));
    const bool peerMapsHu =
        settings.methods.count("plastimatch") && plastimatchMapsHu(file->info().density);
    std::vector<float> values;
    auto volume = readAll(*file, peerMapsHu ? &values : nullptr);
    file.reset();
    const auto hounsfield =
        peerMapsHu ? hounsfieldUnits(volume->info(), std::move(values)) : nullptr;
    std::printf("volume       %s %lldx%lldx%lld, %s, %d threads\n", volume->info().name.c_str(),
                (long long)volume->info().dims[0], (long long)volume->info().dims[1],
                (long long)volume->info().dims[2], toString(settings.size).c_str(), workerCount());

    Evaluation evaluation(settings, *volume,
                          makeViews(settings, *volume, parseViews(args.get("views")),
                                    !args.has("no-reference-check")),
                          hounsfield.get());
    evaluation.run();
    writeCsv(settings.out / "results.csv", evaluation.rows());
    printSummary(evaluation.rows());
    std::printf("\nwrote %s (%zu rows)\n", (settings.out / "results.csv").string().c_str(),
                evaluation.rows().size());
    if (!args.has("no-plot")) drawCharts("plot_eval.py", settings.out / "results.csv");
    return 0;
}

}  // namespace mcvr
