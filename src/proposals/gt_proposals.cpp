#include <stdexcept>
#include <string>

#include "frustum3d/proposals/proposal.hpp"

namespace frustum3d {

std::vector<Proposal> GenerateGtProposals(const Frame& frame, const GtProposalConfig& config) {
    std::vector<Proposal> proposals;
    std::vector<ProjectedPoints> projected(frame.cameras.size());
    PointBlocks blocks;
    if (config.crop_frustums) ComputePointBlocks(frame.points, &blocks);
    for (size_t c = 0; c < frame.cameras.size(); ++c) {
        const PinholeCamera& camera = frame.cameras[c].camera;
        ValidateCamera(camera, (frame.token + " " + frame.cameras[c].name).c_str());
        if (config.crop_frustums) {
            ProjectPoints(frame.points, camera, &projected[c], kCropWindowMargin, &blocks);
        }
    }
    for (size_t a = 0; a < frame.annotations.size(); ++a) {
        const Annotation& annotation = frame.annotations[a];
        // KITTI DontCare regions carry no 3D box (sizes -1); they are not objects to propose.
        if (!IsValidBox(annotation.box)) continue;
        int best_camera = -1;
        double best_area = 0.0;
        const size_t first_new = proposals.size();
        for (size_t c = 0; c < frame.cameras.size(); ++c) {
            const auto box2d =
                ProjectBoxToImage(annotation.box, frame.cameras[c].camera, config.frustum);
            if (!box2d) continue;
            if (config.all_cameras || box2d->Area() > best_area) {
                Proposal proposal;
                proposal.sample_token = frame.token;
                proposal.camera_index = int(c);
                proposal.camera_name = frame.cameras[c].name;
                proposal.annotation_token = annotation.token;
                proposal.annotation_index = int(a);
                proposal.detection_class = annotation.detection_class;
                proposal.box2d = *box2d;
                proposal.gt_box = annotation.box;
                proposal.num_lidar_pts = annotation.num_lidar_pts;
                proposal.visibility = annotation.visibility;
                if (config.all_cameras || best_camera < 0) {
                    proposals.push_back(std::move(proposal));
                } else {
                    proposals.back() = std::move(proposal);
                }
                best_camera = int(c);
                best_area = box2d->Area();
            }
        }
        for (size_t p = first_new; config.crop_frustums && p < proposals.size(); ++p) {
            CropFrustum(projected[proposals[p].camera_index], proposals[p].box2d, config.frustum,
                        &proposals[p].frustum_indices);
        }
    }
    return proposals;
}

void CropFrustums(const Frame& frame, int camera_index, const FrustumConfig& config,
                  std::vector<Proposal>* proposals) {
    if (camera_index < 0 || size_t(camera_index) >= frame.cameras.size()) {
        throw std::out_of_range("camera index " + std::to_string(camera_index) + " out of range");
    }
    ProjectedPoints projected;
    const PinholeCamera& camera = frame.cameras[camera_index].camera;
    ProjectPoints(frame.points, camera, &projected);
    for (Proposal& proposal : *proposals) {
        if (proposal.camera_index == camera_index) {
            CropFrustum(projected, proposal.box2d, config, &proposal.frustum_indices);
        }
    }
}

}  // namespace frustum3d
