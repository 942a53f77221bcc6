#pragma once
// Fixture: the renderer header the base fixture wrongly includes.
