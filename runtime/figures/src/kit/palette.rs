//! The figures' colours: the five of the palette a figure cycles through
//! (matplotlib's first five), grey and black.

use plotters::style::RGBColor;

pub const BLUE_: RGBColor = RGBColor(31, 119, 180);
pub const ORANGE_: RGBColor = RGBColor(230, 120, 20);
pub const GREEN_: RGBColor = RGBColor(44, 160, 44);
pub const RED_: RGBColor = RGBColor(214, 39, 40);
pub const PURPLE_: RGBColor = RGBColor(148, 103, 189);
pub const GREY_: RGBColor = RGBColor(110, 110, 110);
pub const BLACK_: RGBColor = RGBColor(0, 0, 0);
pub const PALETTE: [RGBColor; 5] = [BLUE_, ORANGE_, GREEN_, RED_, PURPLE_];
