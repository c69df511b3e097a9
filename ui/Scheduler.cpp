#include "ui/Scheduler.hpp"

#include "core/cones/ConeMapFile.hpp"
#include "core/relief/MaxMip.hpp"
#include "ui/Document.hpp"
#include "ui/JobManager.hpp"
#include "ui/StatusText.hpp"
#include "ui/Thumbnails.hpp"

#include <QThreadPool>

namespace relievo::ui {

const char* jobKindName(JobKind kind) {
    switch (kind) {
    case JobKind::Model: return "model";
    case JobKind::Normals: return "normals";
    case JobKind::RelaxedCones: return "relaxed cones";
    case JobKind::ConservativeCones: return "conservative cones";
    case JobKind::Environment: return "environment";
    case JobKind::ProbePreview: return "probe preview";
    case JobKind::Macro: return "macro";
    case JobKind::Horizon: return "horizon map";
    }
    return "unknown";
}

JobKind coneJob(ConeKind kind) { return kind == ConeKind::Relaxed ? JobKind::RelaxedCones : JobKind::ConservativeCones; }

std::optional<HorizonKey> horizonKey(const Project& project) {
    const RenderSettings& r = project.render;
    if (r.shadowMethod != ShadowMethod::Horizon || !r.shadows || r.lighting != LightingMode::LightSet) return std::nullopt;
    if (!methodSearches(r.method) && !(project.splitView && methodSearches(project.splitMethod))) return std::nullopt;
    HorizonKey key;
    key.model = scene::modelKey(project);
    key.tiling = r.tiling;
    return key;
}

namespace {

int coneIndex(ConeKind k) { return k == ConeKind::Relaxed ? 0 : 1; }
ConeKind coneKindAt(int i) { return i == 0 ? ConeKind::Relaxed : ConeKind::Conservative; }

// Drops what may be the last reference to a large product on the pool: freeing gigabytes of
// pixels is not the GUI thread's business either.
template <class T> void retire(std::shared_ptr<const T> p) {
    if (p && p.use_count() == 1) QThreadPool::globalInstance()->start([q = std::move(p)]() mutable { q.reset(); });
}

std::shared_ptr<const ModelProduct> makeModel(const scene::ModelKey& key, Progress& progress) {
    auto m = std::make_shared<ModelProduct>();
    m->key = key;
    m->model = scene::buildModel(key, &progress);  // computes the depth hash too
    m->depthThumb = depthThumbnail(m->model.depth);
    m->colorThumb = colourThumbnail(m->model.color);
    m->info = QString::fromStdString(m->model.info());
    return m;
}

}  // namespace

Scheduler::Scheduler(Document* document, JobManager* jobs, QObject* parent) : QObject(parent), doc_(document), jobs_(jobs) {
    connect(doc_, &Document::changed, this, &Scheduler::onDocumentChanged);
    update();
}

Scheduler::~Scheduler() {
    blockSignals(true);  // the window is going: nobody is to be told
    cancelRequest();
    cancel(model_);
    cancel(normals_);
    for (auto& c : cones_) cancel(c);
    cancel(environment_);
    cancel(preview_);
    cancel(macro_);
    cancel(horizon_);
}

template <class K, class V> void Scheduler::cancel(Slot<K, V>& slot) {
    if (slot.job && jobs_) jobs_->cancel(slot.job);
    if (slot.job || slot.runningKey) ++slot.generation;  // whatever it still delivers is dropped
    slot.job = 0;
    slot.runningKey.reset();
}

template <class K, class V, class StartJob> void Scheduler::aim(Slot<K, V>& slot, const K& key, StartJob startJob) {
    if (slot.stoppedKey && !(*slot.stoppedKey == key)) clearStop(slot);  // another key: the user's cancel was of that one
    if (slot.settled(key)) {
        if (slot.runningKey && !(*slot.runningKey == key)) cancel(slot);
        return;
    }
    if (slot.runningKey == key) return;
    startJob();
}

template <class K, class V, class Work, class Land>
void Scheduler::start(Slot<K, V>& slot, JobKind kind, const QString& name, const K& key, Work work, Land land) {
    cancel(slot);  // the superseded job
    const int generation = ++slot.generation;
    slot.runningKey = key;
    started_.push_back(kind);
    emit productStateChanged();
    using Ptr = std::shared_ptr<const V>;
    // A callback may come after the scheduler is gone (the job manager outlived it): nothing to do.
    auto current = [self = QPointer<Scheduler>(this), &slot, generation] {
        if (!self || generation != slot.generation) return false;
        slot.job = 0;
        slot.runningKey.reset();
        return true;
    };
    slot.job = jobs_->start<Ptr>(
        name, std::function<Ptr(Progress&)>(std::move(work)),
        [this, self = QPointer<Scheduler>(this), &slot, current, land](Ptr product) {
            if (!current()) {  // superseded: never lands
                if (self) ++dropped_;
                return;
            }
            clearStop(slot);
            Ptr old = std::exchange(slot.held, std::move(product));
            land();
            retire(std::move(old));
            update();  // products that waited for this one
            emit productStateChanged();
        },
        [this, &slot, current, key, kind](const QString& coreMessage) {
            if (!current()) return;
            const QString message = studioErrorText(coreMessage);
            slot.stoppedKey = key;  // not retried until the key changes or the user asks
            slot.stoppedByUser = false;
            slot.error = message;
            if (kind == JobKind::Environment) {
                // Not the previous probe's lights nor its preview (freed after the views let go).
                if (environment_.held) {
                    auto old = std::exchange(environment_.held, nullptr);
                    emit environmentChanged();
                    retire(std::move(old));
                }
            }
            if (kind == JobKind::Environment || kind == JobKind::ProbePreview) {
                if (preview_.held) {
                    auto old = std::exchange(preview_.held, nullptr);
                    emit probePreviewChanged();
                    retire(std::move(old));
                }
            }
            emit failed(message);
            update();
            emit productStateChanged();
        },
        [this, &slot, current, key] {
            if (!current()) return;
            // Stopped by the user: the previous product stays, and the job is not started again
            // (a zoom, an exposure change, another product landing) until the key changes or
            // the user asks with compute().
            slot.stoppedKey = key;
            slot.stoppedByUser = true;
            slot.error.clear();
            emit productStateChanged();
        });
}

void Scheduler::onDocumentChanged(const ChangeSet& changes) {
    // A camera drag: nothing to build. The horizon map's need is decided by view settings.
    if (changes.products.without(Product::View).empty() &&
        !changes.any({Param::ShadowMethod, Param::Shadows, Param::LightingMode, Param::SplitView, Param::SplitMethod}))
        return;
    if (changes.params.all()) {
        // New or Open: the user asks for everything again, so earlier failures are retried
        // (a file fixed meanwhile loads now).
        clearStop(model_);
        clearStop(normals_);
        for (auto& c : cones_) clearStop(c);
        clearStop(environment_);
        clearStop(preview_);
        clearStop(macro_);
        clearStop(horizon_);
    }
    if (changes.touches(Product::Model)) {
        failedRequest_.reset();
        if (requested_ && !(*requested_ == doc_->project().model)) cancelRequest();
    }
    update();
}

void Scheduler::update() {
    const Project& p = doc_->project();

    // Model.
    const scene::ModelKey mk = scene::modelKey(p);
    aim(model_, mk, [&] {
        start(model_, JobKind::Model, tr("Load model"), mk, [mk](Progress& pr) { return makeModel(mk, pr); },
              [this] { emit modelChanged(); });
    });
    const std::shared_ptr<const ModelProduct> model = model_.held && model_.held->key == mk ? model_.held : nullptr;

    // Macrostructure: its own product (a triangle size or adaptive error change rebuilds only
    // it); none for the plane. Built beside the model, not after it.
    const std::optional<scene::MacroKey> mak = scene::macroKey(p);
    if (!mak) {
        cancel(macro_);
        clearStop(macro_);
    } else aim(macro_, *mak, [&] {
        start(macro_, JobKind::Macro, tr("Build model mesh"), *mak,
              [key = *mak](Progress& pr) {
                  auto m = std::make_shared<MacroProduct>();
                  m->key = key;
                  m->macro = scene::buildMacro(key, &pr);
                  m->info = QString::fromStdString(m->macro.info());
                  return std::shared_ptr<const MacroProduct>(std::move(m));
              },
              [this] { emit macroChanged(); });
    });
    updateShownMacro(p);

    // Normals (with the model, as the renderer's scene).
    const scene::NormalsKey nk = scene::normalsKey(p);
    if (!model) cancel(normals_);  // a job for another model's normals is of no use
    else aim(normals_, nk, [&] {
        start(normals_, JobKind::Normals, tr("Compute normals"), nk,
              [model, nk](Progress& pr) {
                  auto s = std::make_shared<SceneProduct>();
                  s->key = nk;
                  Image normals = scene::buildNormals(model->model, nk, &pr);
                  // Copies on the pool: the model stays shared with the cone jobs. The maxmip
                  // pyramid is built here too, so that the view only uploads it.
                  auto textures = std::make_shared<render::SceneTextures>(model->model.depth, std::move(normals),
                                                                          model->model.color);
                  if (pr.cancelled()) throw Cancelled();
                  textures->maxmip = std::make_shared<const MaxMipPyramid>(textures->depth);
                  s->textures = std::move(textures);
                  return std::shared_ptr<const SceneProduct>(std::move(s));
              },
              [this] { emit sceneChanged(); });
    });

    updateCones(p, model);
    updateHorizon(p, model);

    // Environment.
    const std::optional<scene::EnvironmentKey> ek = scene::environmentKey(p);
    if (!ek) {
        cancel(environment_);
        clearStop(environment_);
        if (environment_.held) {
            auto old = std::exchange(environment_.held, nullptr);
            emit environmentChanged();
            retire(std::move(old));
        }
    } else aim(environment_, *ek, [&] {
        const QString name = ek->lightSetPath.empty() ? tr("Median cut (%n light(s))", "", ek->lightCount) : tr("Light set");
        start(environment_, JobKind::Environment, name, *ek,
              [key = *ek](Progress& pr) {
                  auto e = std::make_shared<EnvironmentProduct>();
                  e->key = key;
                  e->environment = scene::buildEnvironment(key, &pr);
                  QStringList lines;
                  for (const std::string& w : e->environment.warnings) lines << QString::fromStdString(w);
                  for (const std::string& n : e->environment.notes) lines << QString::fromStdString(n);
                  e->info = lines.join('\n');
                  return std::shared_ptr<const EnvironmentProduct>(std::move(e));
              },
              [this] { emit environmentChanged(); });
    });

    // Probe preview, from the environment of the current key.
    const std::optional<scene::ProbePreviewKey> pk = scene::probePreviewKey(p);
    const auto environment = environment_.held && ek && environment_.held->key == *ek ? environment_.held : nullptr;
    if (!pk) {
        cancel(preview_);
        clearStop(preview_);
        if (preview_.held) {
            auto old = std::exchange(preview_.held, nullptr);
            emit probePreviewChanged();
            retire(std::move(old));
        }
    } else if (!environment) {
        cancel(preview_);  // the previous preview stays until the new environment has one
    } else aim(preview_, *pk, [&] {
        start(preview_, JobKind::ProbePreview, tr("Probe preview"), *pk,
              [environment, key = *pk](Progress&) {
                  auto pr = std::make_shared<PreviewProduct>();
                  pr->key = key;
                  pr->image = displayImage(scene::buildProbePreview(environment->environment, key.exposure));
                  return std::shared_ptr<const PreviewProduct>(std::move(pr));
              },
              [this] { emit probePreviewChanged(); });
    });
}

void Scheduler::updateShownMacro(const Project& p) {
    const scene::ModelKey mk = scene::modelKey(p);
    if (!model_.settled(mk)) return;  // the maps that go with it are loading: what is shown stays
    const std::optional<scene::MacroKey> want = scene::macroKey(p);
    std::shared_ptr<const MacroProduct> next;
    if (want) {
        if (!(macro_.held && macro_.held->key == *want)) {
            mismatch_.clear();
            return;  // building, failed or cancelled: the last good one stays
        }
        next = macro_.held;
        if (model_.held && model_.held->key == mk) {
            try {
                scene::checkMacroMaps(next->macro, model_.held->model, p.model);
            } catch (const std::exception& e) {
                const QString message = studioErrorText(QString::fromUtf8(e.what()));
                if (message != mismatch_) {
                    mismatch_ = message;
                    emit failed(message);
                    emit productStateChanged();
                }
                return;
            }
        }
    }
    if (!mismatch_.isEmpty()) {
        mismatch_.clear();
        emit productStateChanged();
    }
    if (next == shownMacro_) return;
    auto old = std::exchange(shownMacro_, std::move(next));
    emit shownMacroChanged();  // the viewport lets go of the old one
    retire(std::move(old));
}

std::shared_ptr<const MacroProduct> Scheduler::macro() const {
    const auto want = scene::macroKey(doc_->project());
    return want && macro_.held && macro_.held->key == *want ? macro_.held : nullptr;
}

void Scheduler::updateCones(const Project& p, const std::shared_ptr<const ModelProduct>& model) {
    const std::vector<scene::ConeKey> wanted = scene::coneKeys(p);
    for (int i = 0; i < 2; ++i) {
        Slot<scene::ConeKey, ConeResult>& slot = cones_[i];
        const scene::ConeKey* want = nullptr;
        for (const scene::ConeKey& k : wanted)
            if (k.kind == coneKindAt(i)) want = &k;
        // Not needed, or its model is not here yet: a running job is of no use. A held map stays
        // (switching back to its method finds it). Choosing a cone method again is asking for
        // its map again: a cancel or failure is forgotten once no shown method needs the map.
        if (!want || !model) {
            cancel(slot);
            if (!want) clearStop(slot);
            continue;
        }
        const scene::ConeKey key = *want;
        aim(slot, key, [&] {
        start(slot, i == 0 ? JobKind::RelaxedCones : JobKind::ConservativeCones,
              tr("Cone map (%1)").arg(QString::fromUtf8(coneKindName(key.kind))), key,
              [model, key](Progress& pr) {
                  auto c = std::make_shared<ConeResult>();
                  c->key = key;
                  ConeCache cache;
                  c->product = scene::buildConeMap(model->model, key, &cache, &pr);  // the cache key is hashed here
                  c->thumb = coneThumbnail(c->product.cone);
                  return std::shared_ptr<const ConeResult>(std::move(c));
              },
              [this, &slot] {
                  const ConeResult& c = *slot.held;
                  if (!c.product.cacheKey.empty())
                      doc_->setDerived([&](Project& q) {
                          (c.key.kind == ConeKind::Relaxed ? q.relaxedConeKey : q.conservativeConeKey) = c.product.cacheKey;
                      });
                  emit conesChanged();
              });
        });
    }
}

void Scheduler::updateHorizon(const Project& p, const std::shared_ptr<const ModelProduct>& model) {
    const std::optional<HorizonKey> want = horizonKey(p);
    // Not needed, or its model is not here yet: a running job is of no use (its result never
    // lands). A held map stays; asking for horizon shadows again forgets a cancel or failure.
    if (!want || !model) {
        cancel(horizon_);
        if (!want) clearStop(horizon_);
        return;
    }
    const HorizonKey key = *want;
    aim(horizon_, key, [&] {
        start(horizon_, JobKind::Horizon, tr("Horizon map"), key,
              [model, key](Progress& pr) {
                  auto h = std::make_shared<HorizonProduct>();
                  h->key = key;
                  HorizonMapOptions options;
                  options.sectors = key.sectors;
                  options.tiling = key.tiling;
                  std::string message;
                  // Through the cone maps' cache folder: a depth seen before loads in milliseconds.
                  h->map = horizonMapFor(model->model.depth, options, ConeCache::defaultFolder(), &pr, &h->fromCache,
                                         &message);
                  h->message = QString::fromStdString(message);
                  return std::shared_ptr<const HorizonProduct>(std::move(h));
              },
              [this] { emit horizonChanged(); });
    });
}

std::shared_ptr<const HorizonProduct> Scheduler::horizon() const {
    const auto& shown = normals_.held;
    const auto& h = horizon_.held;
    if (!shown || !h || !(h->key.model == shown->key.model) || h->key.tiling != doc_->project().render.tiling) return nullptr;
    return h;
}

std::shared_ptr<const ConeResult> Scheduler::cone(ConeKind kind) const {
    const auto& shown = normals_.held;
    if (!shown) return nullptr;
    const bool tiling = doc_->project().render.tiling;
    std::shared_ptr<const ConeResult> best;
    for (const auto& slot : cones_) {
        const auto& c = slot.held;
        if (!c || c->product.kind != kind || !(c->key.model == shown->key.model) || c->key.tiling != tiling) continue;
        if (!best || c->key.kind == kind) best = c;  // the map computed for this kind first
    }
    return best;
}

void Scheduler::cancelRequest() {
    const bool pending = requestJob_ != 0;
    if (requestJob_ && jobs_) jobs_->cancel(requestJob_);
    requestJob_ = 0;
    ++requestGeneration_;
    requested_.reset();
    if (pending) emit requestEnded(false, true);  // exactly one end per request
}

void Scheduler::requestModel(const QString& text, const std::function<void(Project&)>& change) {
    failedRequest_.reset();
    Project candidate = doc_->project();
    if (requested_) candidate.model = *requested_;  // build on the load in flight
    const ModelInputs base = candidate.model;
    change(candidate);
    if (requested_ && candidate.model == *requested_) return;  // that is being loaded already
    cancelRequest();                                            // superseded
    if (candidate.model == doc_->project().model) {             // back to what the document has
        emit requestEnded(false, false);
        return;
    }
    const ModelInputs inputs = candidate.model;
    auto commit = [this, text, inputs, base] {
        doc_->edit(text, [&](Project& p) {
            ModelInputs next = inputs;
            // The macrostructure is not part of the load: an edit of it made meanwhile stays,
            // unless this request changes it itself.
            if (inputs.geometryPath == base.geometryPath && inputs.meshPath == base.meshPath &&
                inputs.demoModel == base.demoModel && !p.model.demoModel) {
                next.geometryPath = p.model.geometryPath;
                next.meshPath = p.model.meshPath;
            }
            if (inputs.triangleSize == base.triangleSize) next.triangleSize = p.model.triangleSize;
            if (inputs.adaptiveError == base.adaptiveError) next.adaptiveError = p.model.adaptiveError;
            p.model = next;
        });
    };
    const scene::ModelKey key = scene::modelKey(candidate);
    if (model_.held && model_.held->key == key) {  // already loaded (the document moved away from it)
        cancel(model_);                             // a load of the key being left must not land
        commit();
        emit requestEnded(true, false);
        return;
    }
    requested_ = inputs;
    const int generation = ++requestGeneration_;
    started_.push_back(JobKind::Model);
    auto current = [this, self = QPointer<Scheduler>(this), generation] {
        if (!self || generation != requestGeneration_) return false;
        requestJob_ = 0;
        requested_.reset();
        return true;
    };
    requestJob_ = jobs_->start<std::shared_ptr<const ModelProduct>>(
        tr("Load model"), [key](Progress& pr) { return makeModel(key, pr); },
        [this, self = QPointer<Scheduler>(this), current, commit](std::shared_ptr<const ModelProduct> m) {
            if (!current()) {  // superseded: never lands
                if (self) ++dropped_;
                return;
            }
            // It becomes the held model; the document's edit then asks for exactly it.
            cancel(model_);
            clearStop(model_);
            auto old = std::exchange(model_.held, std::move(m));
            emit modelChanged();
            retire(std::move(old));
            commit();
            update();
            emit requestEnded(true, false);
        },
        [this, current, inputs](const QString& message) {
            if (!current()) return;
            failedRequest_ = inputs;
            const QString text = studioErrorText(message);
            emit failed(text);
            emit requestFailed(text);
            emit requestEnded(false, false);
        },
        [this, current] {
            if (current()) emit requestEnded(false, true);
        });
}

ProductState Scheduler::state(JobKind kind) const {
    const Project& p = doc_->project();
    const scene::ModelKey mk = scene::modelKey(p);
    const bool modelHere = model_.held && model_.held->key == mk;
    switch (kind) {
    case JobKind::Model: return model_.stateFor(mk);
    case JobKind::Normals: return modelHere ? normals_.stateFor(scene::normalsKey(p)) : ProductState::Waiting;
    case JobKind::RelaxedCones:
    case JobKind::ConservativeCones: {
        const ConeKind ck = kind == JobKind::RelaxedCones ? ConeKind::Relaxed : ConeKind::Conservative;
        for (const scene::ConeKey& k : scene::coneKeys(p))
            if (k.kind == ck) return modelHere ? cones_[coneIndex(ck)].stateFor(k) : ProductState::Waiting;
        return ProductState::NotNeeded;
    }
    case JobKind::Environment: {
        const auto ek = scene::environmentKey(p);
        return ek ? environment_.stateFor(*ek) : ProductState::NotNeeded;
    }
    case JobKind::ProbePreview: {
        const auto ek = scene::environmentKey(p);
        const auto pk = scene::probePreviewKey(p);
        if (!ek || !pk) return ProductState::NotNeeded;
        if (!(environment_.held && environment_.held->key == *ek)) return ProductState::Waiting;
        return preview_.stateFor(*pk);
    }
    case JobKind::Macro: {
        const auto want = scene::macroKey(p);
        if (!want) return ProductState::NotNeeded;
        const ProductState s = macro_.stateFor(*want);
        return s == ProductState::Ready && !mismatch_.isEmpty() ? ProductState::Failed : s;
    }
    case JobKind::Horizon: {
        const auto hk = horizonKey(p);
        if (!hk) return ProductState::NotNeeded;
        return modelHere ? horizon_.stateFor(*hk) : ProductState::Waiting;
    }
    }
    return ProductState::NotNeeded;
}

QString Scheduler::failure(JobKind kind) const {
    if (state(kind) != ProductState::Failed) return {};
    switch (kind) {
    case JobKind::Model: return model_.error;
    case JobKind::Normals: return normals_.error;
    case JobKind::RelaxedCones: return cones_[0].error;
    case JobKind::ConservativeCones: return cones_[1].error;
    case JobKind::Environment: return environment_.error;
    case JobKind::ProbePreview: return preview_.error;
    case JobKind::Macro: return mismatch_.isEmpty() ? macro_.error : mismatch_;
    case JobKind::Horizon: return horizon_.error;
    }
    return {};
}

void Scheduler::compute(JobKind kind) {
    switch (kind) {
    case JobKind::Model: clearStop(model_); break;
    case JobKind::Normals: clearStop(normals_); break;
    case JobKind::RelaxedCones: clearStop(cones_[0]); break;
    case JobKind::ConservativeCones: clearStop(cones_[1]); break;
    case JobKind::Environment: clearStop(environment_); break;
    case JobKind::ProbePreview: clearStop(preview_); break;
    case JobKind::Macro: clearStop(macro_); break;
    case JobKind::Horizon: clearStop(horizon_); break;
    }
    update();
    emit productStateChanged();
}

bool Scheduler::ready() const {
    if (requestJob_ || model_.job || normals_.job || cones_[0].job || cones_[1].job || environment_.job || preview_.job ||
        macro_.job || horizon_.job)
        return false;
    const Project& p = doc_->project();
    const scene::ModelKey mk = scene::modelKey(p);
    if (!model_.settled(mk)) return false;
    if (model_.held && model_.held->key == mk) {
        if (!normals_.settled(scene::normalsKey(p))) return false;
        for (const scene::ConeKey& k : scene::coneKeys(p))
            if (!cones_[coneIndex(k.kind)].settled(k)) return false;
        if (const auto hk = horizonKey(p); hk && !horizon_.settled(*hk)) return false;
    }
    if (const auto mak = scene::macroKey(p); mak && !macro_.settled(*mak)) return false;
    if (const auto ek = scene::environmentKey(p)) {
        if (!environment_.settled(*ek)) return false;
        if (environment_.held && environment_.held->key == *ek && !preview_.settled(*scene::probePreviewKey(p))) return false;
    }
    return true;
}

}  // namespace relievo::ui
