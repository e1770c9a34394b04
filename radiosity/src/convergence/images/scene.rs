//! The scenes study 4 can time on, each with the pixels its second error measure covers.

use crate::error::{Error, Result};
use crate::reference::metrics::{luminaire_mask, primary_hit_mask};
use crate::scene::Scene;

/// The plane between the two rooms of the built-in two-room scene ([`crate::scene::builtin`]): room
/// A, where the camera is and which is lit only through the door, is `x < ROOM_A_END_X`.
pub const ROOM_A_END_X: f32 = 4.0;

/// A scene of study 4.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StudyScene {
    /// The built-in Cornell box; the second measure leaves out the luminaire and its one-pixel
    /// border (case `masked`), whose anti-aliased edge otherwise dominates.
    Cornell,
    /// The built-in two-room scene; the second measure covers the pixels whose primary hit is
    /// in room A (case `room-a`; the sheet of the shared wall at `x = 4` is left out), the
    /// part a walk from the light serves badly.
    TwoRooms,
}

impl StudyScene {
    /// Every scene, in the order the command line lists them.
    pub const ALL: [StudyScene; 2] = [StudyScene::Cornell, StudyScene::TwoRooms];

    /// The built-in name (`cornell`, `two-rooms`), also the reference cache's key.
    ///
    /// ```
    /// use radiosity::convergence::images::StudyScene;
    /// assert_eq!(StudyScene::from_name("two-rooms"), Some(StudyScene::TwoRooms));
    /// assert_eq!(StudyScene::TwoRooms.name(), "two-rooms");
    /// assert_eq!(StudyScene::from_name("three-rooms"), None);
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            StudyScene::Cornell => "cornell",
            StudyScene::TwoRooms => crate::scene::builtin::TWO_ROOMS,
        }
    }

    /// The scene called `name`, as [`StudyScene::name`] writes it.
    pub fn from_name(name: &str) -> Option<StudyScene> {
        StudyScene::ALL.into_iter().find(|s| s.name() == name)
    }

    /// The scene itself.
    pub fn load(self) -> Result<Scene> {
        match self {
            StudyScene::Cornell => crate::cornell_box(),
            StudyScene::TwoRooms => crate::scene::builtin::scene(crate::scene::builtin::TWO_ROOMS)?
                .map(|(scene, _)| scene)
                .ok_or_else(|| Error::InvalidSetting {
                    name: "scene",
                    reason: "the two-room scene is not built in".into(),
                }),
        }
    }

    /// The case name of the second error measure (`masked` or `room-a`).
    pub fn mask_case(self) -> &'static str {
        match self {
            StudyScene::Cornell => "masked",
            StudyScene::TwoRooms => "room-a",
        }
    }

    /// What the second measure covers, for the study's settings record.
    pub fn mask_description(self) -> &'static str {
        match self {
            StudyScene::Cornell => "masked: all pixels but the luminaire and its 1-pixel border",
            StudyScene::TwoRooms => {
                "room-a: the pixels whose primary hit (through the pixel centre) has x < 4 (room A, without the shared wall's sheet at x = 4)"
            }
        }
    }

    /// The pixels of the second measure at `width` × `height`, row by row from the top.
    ///
    /// ```
    /// use radiosity::convergence::images::StudyScene;
    /// let s = StudyScene::TwoRooms;
    /// let mask = s.mask(&s.load()?, 16, 16)?;
    /// // The camera stands in room A and sees room B only through the door.
    /// let n = mask.iter().filter(|&&m| m).count();
    /// assert!(n > 128 && n < 256, "{n}");
    /// # Ok::<(), radiosity::Error>(())
    /// ```
    pub fn mask(self, scene: &Scene, width: usize, height: usize) -> Result<Vec<bool>> {
        match self {
            StudyScene::Cornell => luminaire_mask(scene, width, height, 1),
            // The wall between the rooms is one sheet at x = 4, and a hit on it lies at 4 up
            // to rounding: the margin leaves the sheet out on either side, whatever the
            // rounding, as scripts/two_rooms_mask.py does.
            StudyScene::TwoRooms => {
                primary_hit_mask(scene, width, height, |p| p.x < ROOM_A_END_X - 1e-4)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn room_a_has_the_pixels_an_independent_ray_caster_counts() {
        // scripts/two_rooms_mask.py casts the camera's rays against the scene file's
        // triangles with its own Möller–Trumbore; it counts 11,820 room-A pixels at 128² and
        // 47,380 at 256².
        let s = StudyScene::TwoRooms;
        let scene = s.load().unwrap();
        for (side, expected) in [(128, 11_820), (256, 47_380)] {
            let n = s
                .mask(&scene, side, side)
                .unwrap()
                .iter()
                .filter(|&&m| m)
                .count();
            assert_eq!(n, expected, "{side}²");
        }
    }
}
