// fixture (never compiled)
#pragma once
