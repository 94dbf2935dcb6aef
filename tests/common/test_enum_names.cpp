// Enum name tables: one table per enum serves parsing (command line, YAML) and naming.
#include <gtest/gtest.h>
#include <locus/common/EnumNames.h>
#include <locus/common/Error.h>
#include <locus/common/YamlParams.h>

#include <string>

namespace
{
enum class Fruit
{
    Apple,
    Pear,
    Plum,
    Unlisted
};
constexpr auto kFruitNames = locus::makeEnumNames<Fruit>(
    "fruit", {{Fruit::Apple, "apple"}, {Fruit::Pear, "pear"}, {Fruit::Plum, "plum"}});
}  // namespace

TEST(EnumNames, ParsesAndNamesEveryValueOfTheTable)
{
    for (const auto& e : kFruitNames.entries)
    {
        EXPECT_EQ(kFruitNames.parse(e.name), e.value);
        EXPECT_STREQ(kFruitNames.name(e.value), e.name);
    }
    EXPECT_STREQ(kFruitNames.name(Fruit::Unlisted), "?");
    EXPECT_FALSE(kFruitNames.find("Apple"));  // case matters
    EXPECT_EQ(kFruitNames.list(", ", " or "), "apple, pear or plum");
}

TEST(EnumNames, UnknownNameIsAnErrorListingTheAllowedOnes)
{
    for (const std::string name : {"kiwi", "", "apple "})
    {
        try
        {
            kFruitNames.parse(name);
            ADD_FAILURE() << "'" << name << "' parsed";
        }
        catch (const locus::Error& e)
        {
            EXPECT_EQ(std::string(e.what()), "fruit '" + name + "': expected apple, pear or plum");
        }
    }
}

TEST(EnumNames, YamlGetterReadsTheTableAndNamesTheKey)
{
    locus::YamlSection s(locus::parseYamlText("a: pear\nb: kiwi\n", "t.yaml"), "t.yaml");
    EXPECT_EQ(s.getEnum("a", Fruit::Apple, kFruitNames), Fruit::Pear);
    EXPECT_EQ(s.getEnum("missing", Fruit::Plum, kFruitNames), Fruit::Plum);
    try
    {
        s.getEnum("b", Fruit::Apple, kFruitNames);
        ADD_FAILURE() << "kiwi read";
    }
    catch (const locus::Error& e)
    {
        EXPECT_NE(std::string(e.what()).find(
                      "t.yaml: key 'b': value 'kiwi' is not one of {apple, pear, plum}"),
                  std::string::npos)
            << e.what();
    }
}
