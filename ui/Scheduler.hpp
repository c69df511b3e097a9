#pragma once
// The studio's pipeline, without widgets: it watches the document, computes each derived
// product's value key with core/scene, and runs the builder of every product whose key changed
// on the pool (ui/JobManager). One generation per product: a job superseded by a newer key is
// cancelled and, should it finish anyway, its result is dropped. Cache keys, hashes, thumbnails
// and info texts are all made inside the jobs, so a result lands on the GUI thread as a pointer.
//
// Products depend on each other as core/scene says: normals, cone maps and the horizon map on
// the model, the probe preview on the environment. A dependent job starts once the product it needs has landed
// for the current key. The viewport and panels read what the scheduler holds; everything it
// holds stays until a product of a newer key replaces it (the previous model stays on screen
// while the next loads).
#include "core/project/Parameters.hpp"
#include "core/relief/HorizonMap.hpp"
#include "core/scene/Scene.hpp"
#include "render/Renderer.hpp"

#include <QImage>
#include <QObject>
#include <QPointer>
#include <QString>

#include <functional>
#include <memory>
#include <optional>
#include <vector>

namespace relievo::ui {

class Document;
class JobManager;

// The model with what the Model panel shows of it.
struct ModelProduct {
    scene::ModelKey key;
    scene::Model model;
    QImage depthThumb, colorThumb;
    QString info;
};

// Model and normals as the renderer takes them (copied into one SceneTextures on the pool).
struct SceneProduct {
    scene::NormalsKey key;
    std::shared_ptr<const render::SceneTextures> textures;
};

struct ConeResult {
    scene::ConeKey key;
    scene::ConeProduct product;  // product.kind may differ from key.kind (an exported map)
    QImage thumb;
};

struct EnvironmentProduct {
    scene::EnvironmentKey key;
    scene::Environment environment;
    QString info;  // notes and warnings, one a line
};

// The macrostructure (a geometry image's grid, an imported mesh, the demo model) with the
// Model panel's line about it. Null in the scheduler means the plane.
struct MacroProduct {
    scene::MacroKey key;
    scene::Macro macro;
    QString info;  // Macro::info(): triangles, hole pixels, warnings
};

// The horizon map (ALGORITHMS.md §11) of a model's depth, for light sets' shadows. Its key is
// the model, the tiling and the sector count (the options horizonMapFor() caches by).
struct HorizonKey {
    scene::ModelKey model;
    bool tiling = false;
    int sectors = HorizonMapOptions{}.sectors;
    bool operator==(const HorizonKey&) const = default;
};
// The horizon map the project asks for: shadow method "horizon", self-shadows on, light-set
// lighting and a searching method shown (alone or in either half of a split view); else none
// (the renderer marches, or draws no shadows at all).
std::optional<HorizonKey> horizonKey(const Project& project);

struct HorizonProduct {
    HorizonKey key;
    HorizonMap map;
    bool fromCache = false;
    QString message;  // the cache's note (a damaged entry recomputed), else empty
};

struct PreviewProduct {
    scene::ProbePreviewKey key;
    QImage image;  // the probe with its median-cut regions, display-referred
};

// The kinds of job the scheduler starts (the test hook records them in order).
enum class JobKind { Model, Normals, RelaxedCones, ConservativeCones, Environment, ProbePreview, Macro, Horizon };
const char* jobKindName(JobKind kind);
// The job that makes the cone map of `kind`.
JobKind coneJob(ConeKind kind);

// Where the product the current project asks for stands.
enum class ProductState {
    NotNeeded,  // the project asks for none (no cone method shown, no probe source)
    Waiting,    // asked for; waits for the product it is made from
    Running,    // its job runs
    Ready,      // held for the current key
    Cancelled,  // the user stopped its job: not started again until its key changes or compute()
    Failed,     // its job failed (failure() says why): not retried until its key changes or compute()
};

class Scheduler : public QObject {
    Q_OBJECT
public:
    Scheduler(Document* document, JobManager* jobs, QObject* parent = nullptr);
    ~Scheduler() override;

    // Loads the model `change` describes; the document takes it (one undo step named `text`)
    // only once it has loaded. A later request builds on this one and supersedes it; a change
    // of the document's model cancels it. Cancel or failure leave everything as it was.
    void requestModel(const QString& text, const std::function<void(Project&)>& change);
    bool requestPending() const { return requestJob_ != 0; }
    // The inputs of the last requestModel() that failed, until the next request or a change of
    // the document's model (the Model panel offers the channels of its depth file).
    const std::optional<ModelInputs>& failedRequest() const { return failedRequest_; }

    std::shared_ptr<const ModelProduct> model() const { return model_.held; }
    // What the viewport shows: the latest model with its normals.
    std::shared_ptr<const SceneProduct> scene() const { return normals_.held; }
    // The cone map of `kind` (the map's kind, not the method's) made for the shown scene.
    std::shared_ptr<const ConeResult> cone(ConeKind kind) const;
    std::shared_ptr<const EnvironmentProduct> environment() const { return environment_.held; }
    std::shared_ptr<const PreviewProduct> probePreview() const { return preview_.held; }
    // The macrostructure built for the current project (null: the plane, or not built yet).
    std::shared_ptr<const MacroProduct> macro() const;
    // The macrostructure the viewport shows (null: the plane). It follows the project once the
    // maps of the current model have landed too (so a new model's mesh and maps appear
    // together) and the two fit (scene::checkMacroMaps); a macro that failed to build, or whose
    // maps do not fit, leaves the last good one shown, with the error sent as failed().
    std::shared_ptr<const MacroProduct> shownMacro() const { return shownMacro_; }
    // The horizon map of the shown scene's model and the document's tiling (null: none yet, or
    // another model's). A map stays held when the project stops asking for it (switching back
    // to horizon shadows finds it); the viewport drops it when the model changes.
    std::shared_ptr<const HorizonProduct> horizon() const;

    // Every product the current project asks for has landed (or failed) and nothing runs.
    bool ready() const;

    // The state of the product `kind` makes, for the current project. A cancelled or failed
    // product stays so through every change that leaves its key alone (camera, light, display,
    // other products' settings); a change of its key or compute() starts it again.
    ProductState state(JobKind kind) const;
    ProductState coneState(ConeKind kind) const { return state(coneJob(kind)); }
    bool cancelled(ConeKind kind) const { return coneState(kind) == ProductState::Cancelled; }
    // Why the product failed (state() == Failed), one line as the studio says it; else empty.
    QString failure(JobKind kind) const;
    // The user asks for the product again: a cancel or failure of its current key is forgotten
    // and its job starts (when what it is made from is there).
    void compute(JobKind kind);

    // Test hook: the jobs started since the last clear, in order, and the results dropped
    // because a newer generation superseded them.
    const std::vector<JobKind>& startedJobs() const { return started_; }
    void clearStartedJobs() { started_.clear(); }
    int droppedResults() const { return dropped_; }

signals:
    void modelChanged();        // model()
    void sceneChanged();        // scene()
    void conesChanged();        // cone()
    void environmentChanged();  // environment()
    void probePreviewChanged(); // probePreview()
    void macroChanged();        // macro() landed
    void shownMacroChanged();   // shownMacro()
    void horizonChanged();      // horizon() landed
    void failed(const QString& message);
    // state() of some product may have changed (a job started, landed, failed or was cancelled).
    void productStateChanged();
    // A requestModel() failed, with the message (also sent as failed()); requestEnded follows.
    void requestFailed(const QString& message);
    // A requestModel() ended: committed to the document, or not (failed, cancelled).
    void requestEnded(bool committed, bool cancelled);

private:
    template <class K, class V> struct Slot {
        std::optional<K> runningKey;
        int job = 0;
        int generation = 0;
        std::shared_ptr<const V> held;
        // The last job for this key failed or was cancelled by the user: it is not started again
        // while the wanted key stays this one, until the user asks (compute()).
        std::optional<K> stoppedKey;
        bool stoppedByUser = false;
        QString error;  // the failure's message
        bool settled(const K& k) const { return (held && held->key == k) || stoppedKey == k; }
        ProductState stateFor(const K& k) const {
            if (held && held->key == k) return ProductState::Ready;
            if (stoppedKey == k) return stoppedByUser ? ProductState::Cancelled : ProductState::Failed;
            if (runningKey == k) return ProductState::Running;
            return ProductState::Waiting;
        }
    };
    template <class K, class V> void cancel(Slot<K, V>& slot);
    // Heads `slot` for `key`: when it holds the key (or the key failed or was cancelled), a job
    // still running for another key is cancelled (its result must not land over the held one);
    // when the key runs already, nothing happens; otherwise `startJob` starts it. A failure or
    // cancel is remembered only while the wanted key stays the same.
    template <class K, class V, class StartJob> void aim(Slot<K, V>& slot, const K& key, StartJob startJob);
    template <class K, class V> void clearStop(Slot<K, V>& slot) {
        slot.stoppedKey.reset();
        slot.stoppedByUser = false;
        slot.error.clear();
    }
    template <class K, class V, class Work, class Land>
    void start(Slot<K, V>& slot, JobKind kind, const QString& name, const K& key, Work work, Land land);

    void onDocumentChanged(const ChangeSet& changes);
    void update();
    void updateCones(const Project& p, const std::shared_ptr<const ModelProduct>& model);
    void updateHorizon(const Project& p, const std::shared_ptr<const ModelProduct>& model);
    void updateShownMacro(const Project& p);
    void cancelRequest();

    Document* doc_;
    // Guarded: the main window's children are destroyed in creation order, the jobs first.
    QPointer<JobManager> jobs_;
    Slot<scene::ModelKey, ModelProduct> model_;
    Slot<scene::NormalsKey, SceneProduct> normals_;
    Slot<scene::ConeKey, ConeResult> cones_[2];  // by the key's kind: relaxed, conservative
    Slot<scene::EnvironmentKey, EnvironmentProduct> environment_;
    Slot<scene::ProbePreviewKey, PreviewProduct> preview_;
    Slot<scene::MacroKey, MacroProduct> macro_;
    Slot<HorizonKey, HorizonProduct> horizon_;
    std::shared_ptr<const MacroProduct> shownMacro_;
    // scene::checkMacroMaps refused the current macro with the current maps (empty: they fit).
    QString mismatch_;
    // A requestModel() in flight.
    int requestJob_ = 0;
    int requestGeneration_ = 0;
    std::optional<ModelInputs> requested_;
    std::optional<ModelInputs> failedRequest_;
    std::vector<JobKind> started_;
    int dropped_ = 0;
};

}  // namespace relievo::ui
